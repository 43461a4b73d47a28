#pragma once
#include <filesystem>
#include <string>
#include <string_view>

namespace spoofguard::common {

/// Lower-case hex SHA-256 of bytes / of a file's bytes (OpenSSL). Throws InputError if unreadable.
std::string sha256_hex(std::string_view bytes);
std::string sha256_file_hex(const std::filesystem::path& file);

}  // namespace spoofguard::common
