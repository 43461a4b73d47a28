#include "spoofguard/common/atomic_write.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "spoofguard/common/error.hpp"

namespace spoofguard::common {
namespace {

[[noreturn]] void fail(const std::filesystem::path& target, const std::string& key,
                       const std::string& what, int err) {
  throw common::InputError(target.string(), key,
                           "expected a writable output directory, got " + what + ": " +
                               std::strerror(err));
}

}  // namespace

StagedFile::StagedFile(const std::filesystem::path& target, std::string_view contents,
                       std::string key)
    : target_(target), key_(std::move(key)) {
  // rename(2) onto a directory fails only at commit(), after other files may have been committed:
  // refuse it here, while nothing is written yet.
  std::error_code ec;
  if (std::filesystem::is_directory(target, ec)) fail(target, key_, "a directory in its place", EISDIR);
  std::filesystem::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::string pattern = (dir / ("." + target.filename().string() + ".XXXXXX")).string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  const int fd = ::mkstemp(buffer.data());
  if (fd < 0) {
    const int err = errno;
    fail(target, key_, "cannot create a temporary file in " + dir.string(), err);
  }
  temp_ = std::filesystem::path(buffer.data());

  auto close_and_fail = [&](const std::string& what) {
    const int err = errno;
    ::close(fd);
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
    fail(target, key_, what + " " + temp_.string(), err);
  };
  // mkstemp creates 0600; generated sources are ordinary files (0644, less the umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0644 & ~mask) != 0) close_and_fail("cannot set the mode of");
  const char* data = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      close_and_fail("cannot write");
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  if (::fsync(fd) != 0) close_and_fail("cannot flush");
  if (::close(fd) != 0) {
    const int err = errno;
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
    fail(target, key_, "cannot close " + temp_.string(), err);
  }
}

StagedFile::StagedFile(StagedFile&& other) noexcept
    : target_(std::move(other.target_)), temp_(std::move(other.temp_)), key_(std::move(other.key_)),
      committed_(other.committed_) {
  other.committed_ = true;  // the moved-from object owns nothing
  other.temp_.clear();
}

StagedFile::~StagedFile() {
  if (!committed_ && !temp_.empty()) {
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
  }
}

void StagedFile::commit() {
  if (committed_) return;
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    const int err = errno;
    fail(target_, key_, "cannot rename " + temp_.string() + " to " + target_.string(), err);
  }
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& target, std::string_view contents, const std::string& key) {
  StagedFile staged(target, contents, key);
  staged.commit();
}

}  // namespace spoofguard::common
