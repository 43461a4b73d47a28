#include "spoofguard/common/number_text.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

#include "spoofguard/common/error.hpp"

namespace spoofguard::common::text {

std::string number(double x, int significant_digits) {
  if (!std::isfinite(x)) return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
  if (significant_digits < 1 || significant_digits > 17) {
    throw InternalError("common/number_text: significant digits must be 1..17, got " +
                        std::to_string(significant_digits));
  }
  // "-d.dddddddddddddddde-308": 17 digits, sign, point, exponent; 32 leaves room.
  char buffer[32];
  const std::to_chars_result written =
      std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::general, significant_digits);
  if (written.ec != std::errc()) throw InternalError("common/number_text: std::to_chars overflowed its buffer");
  return std::string(buffer, written.ptr);
}

std::string exact(double x) { return number(x, 17); }

std::string shortest(double x) {
  if (!std::isfinite(x)) return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
  char buffer[32];  // the shortest round trip is at most 17 digits, sign, point and exponent
  const std::to_chars_result written = std::to_chars(buffer, buffer + sizeof buffer, x);
  if (written.ec != std::errc()) throw InternalError("common/number_text: std::to_chars overflowed its buffer");
  return std::string(buffer, written.ptr);
}

std::string fixed(double x, int decimals) {
  if (!std::isfinite(x)) return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
  if (decimals < 0 || decimals > 17) {
    throw InternalError("common/number_text: decimals must be 0..17, got " + std::to_string(decimals));
  }
  // 1e308 in fixed notation has 309 digits, then the point and 17 decimals.
  char buffer[340];
  const std::to_chars_result written =
      std::to_chars(buffer, buffer + sizeof buffer, x, std::chars_format::fixed, decimals);
  if (written.ec != std::errc()) throw InternalError("common/number_text: std::to_chars overflowed its buffer");
  return std::string(buffer, written.ptr);
}

std::optional<double> parse(std::string_view text) {
  double value = 0;
  const char* const end = text.data() + text.size();
  const std::from_chars_result read = std::from_chars(text.data(), end, value);
  if (read.ec != std::errc() || read.ptr != end || text.empty()) return std::nullopt;
  return value;
}

}  // namespace spoofguard::common::text
