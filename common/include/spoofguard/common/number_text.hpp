#pragma once
// The one way spoofguard turns numbers into text: std::to_chars, so the bytes never depend on the
// process locale (a comma-decimal LC_NUMERIC or a global std::locale changes nothing), and a
// value written with exact() reads back to the same double.
#include <optional>
#include <string>
#include <string_view>

namespace spoofguard::common::text {

/// `significant_digits` significant digits, as printf's "%.<digits>g" in the C locale;
/// "inf", "-inf", "nan" for non-finite values.
std::string number(double x, int significant_digits = 6);

/// 17 significant digits ("%.17g" in the C locale): reads back to the same double. For files
/// (CSV, JSON, TOML) and for messages that must show the exact value.
std::string exact(double x);

/// The shortest text that reads back to the same double ("0.025", not exact()'s
/// "0.025000000000000001"): std::to_chars without a precision. For values a person types back into
/// a file (a model file change synth advises). "inf", "-inf", "nan" for non-finite values.
std::string shortest(double x);

/// `decimals` digits after the point, as printf's "%.<decimals>f" in the C locale (for tables:
/// "0.1235 m"); "inf", "-inf", "nan" for non-finite values. decimals in 0..17.
std::string fixed(double x, int decimals);

/// The whole of `text` read as a decimal number ("0.25", "-1e-300", "17"), std::from_chars, so
/// a comma-decimal locale changes nothing (std::strtod would stop at the '.'); the double nearest
/// the text, as strtod in the C locale gives. Nothing for empty text, trailing characters, or a
/// value out of the range of double.
std::optional<double> parse(std::string_view text);

/// "R x C" of anything with rows() and cols() (an Eigen matrix, say).
template <typename Matrix>
std::string shape(const Matrix& m) {
  return std::to_string(m.rows()) + " x " + std::to_string(m.cols());
}

}  // namespace spoofguard::common::text
