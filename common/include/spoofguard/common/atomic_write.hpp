#pragma once
// Atomic file output (docs/design.md: a failed run never leaves a partial file behind).
#include <filesystem>
#include <string>
#include <string_view>

namespace spoofguard::common {

/// A complete temporary file beside its target, not yet visible under the target's name.
/// commit() renames it over the target; the destructor removes it if it was never committed.
class StagedFile {
 public:
  /// Creates "<dir>/.<name>.XXXXXX" (mkstemp), writes `contents`, fsyncs and closes it.
  /// Throws common::InputError(target, key, ...) when any of that fails; `key` names the argument
  /// or option field that chose the target ("out_dir"), which a tool's table turns into its flag.
  StagedFile(const std::filesystem::path& target, std::string_view contents, std::string key);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  StagedFile(StagedFile&& other) noexcept;
  StagedFile& operator=(StagedFile&&) = delete;

  /// rename(2) over the target (atomic on POSIX file systems). Throws common::InputError.
  void commit();
  const std::filesystem::path& target() const noexcept { return target_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  std::string key_;
  bool committed_ = false;
};

/// Stages and commits one file (`key` as for StagedFile).
void write_file_atomically(const std::filesystem::path& target, std::string_view contents, const std::string& key);

}  // namespace spoofguard::common
