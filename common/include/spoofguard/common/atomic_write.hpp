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
  /// Throws common::InputError(target, option, ...) when any of that fails; `option` names the
  /// command-line option that chose the target.
  StagedFile(const std::filesystem::path& target, std::string_view contents, std::string option = "--out");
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
  std::string option_;
  bool committed_ = false;
};

/// Stages and commits one file.
void write_file_atomically(const std::filesystem::path& target, std::string_view contents);

}  // namespace spoofguard::common
