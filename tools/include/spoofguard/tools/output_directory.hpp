#pragma once
// An output folder of a spoofguard tool (docs/design.md: a failed run leaves nothing behind).
#include <filesystem>
#include <system_error>

#include "spoofguard/common/error.hpp"

namespace spoofguard::tools {

/// Creates the output folder; remembers whether this run created it, so a failure can take it back.
class OutputDirectory {
 public:
  explicit OutputDirectory(const std::filesystem::path& dir) : dir_(dir) {
    std::error_code error;
    const bool existed = std::filesystem::exists(dir, error);
    if (existed && !std::filesystem::is_directory(dir, error)) {
      throw common::InputError(dir.string(), "--out", "expected a directory, got an existing non-directory");
    }
    if (!existed) {
      if (!std::filesystem::create_directories(dir, error) || error) {
        throw common::InputError(dir.string(), "--out",
                             "expected a directory that can be created (" + error.message() + ")");
      }
      created_ = true;
    }
  }
  void keep() { created_ = false; }
  ~OutputDirectory() {
    if (created_) {
      std::error_code ignored;
      std::filesystem::remove_all(dir_, ignored);
    }
  }
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

 private:
  std::filesystem::path dir_;
  bool created_ = false;
};

}  // namespace spoofguard::tools
