#pragma once
#include <cstddef>
#include <filesystem>
#include <string>

namespace spoofguard::common {

/// Input files (models, scenarios, paths, gains records) are small text files; anything larger
/// is refused before it is read whole (a device like /dev/zero, a wrong file).
inline constexpr std::size_t kMaxInputFileBytes = 16u << 20;  // 16 MiB

/// Reads a regular file's bytes. InputError(file, "file", "expected a readable <what>, got ...")
/// when it is missing, a directory or another non-regular file, unreadable, or too large.
std::string read_input_file(const std::filesystem::path& file, const std::string& what = "file");

}  // namespace spoofguard::common
