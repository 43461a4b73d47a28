#pragma once
// Running gnuplot without a shell, shared by the figures of one run, of a campaign and of
// spoofguard-synth's trade-off sweep (public: synth uses it).
#include <filesystem>
#include <string>

namespace spoofguard::common {

/// A gnuplot single-quoted string: a ' inside is written twice (gnuplot's only escape there).
std::string gnuplot_quoted(const std::string& text);

/// First line of a file that is not blank, for a one-line report of what gnuplot complained about.
std::string first_line(const std::filesystem::path& file);

/// Runs `gnuplot script` without a shell (no quoting of user paths through /bin/sh), its stderr
/// into `log`. Returns 0 on success, the exit status otherwise, -1 if gnuplot is not on PATH.
int run_gnuplot(const std::filesystem::path& script, const std::filesystem::path& log);

/// Runs the script with its log in `dir`; on success removes the log and returns an empty string,
/// otherwise calls `remove_outputs` and returns why, ending with "; <written> are written".
std::string render(const std::filesystem::path& script, const std::filesystem::path& dir,
                   void (*remove_outputs)(const std::filesystem::path&), const std::string& written);

}  // namespace spoofguard::common
