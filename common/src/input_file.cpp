#include "spoofguard/common/input_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

#include "spoofguard/common/error.hpp"

namespace spoofguard::common {

std::string read_input_file(const std::filesystem::path& file, const std::string& what) {
  const auto fail = [&](const std::string& got) {
    throw InputError(file.string(), "file", "expected a readable " + what + ", got " + got);
  };
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (std::filesystem::is_directory(status)) fail("a directory");
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    fail("something that is not a regular file");
  }
  errno = 0;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    const int err = errno;
    fail(err != 0 ? std::strerror(err) : "an error opening it");
  }
  std::string bytes;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    bytes.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (bytes.size() > kMaxInputFileBytes) fail("more than 16 MiB");
  }
  if (in.bad()) fail("a read error");
  return bytes;
}

}  // namespace spoofguard::common
