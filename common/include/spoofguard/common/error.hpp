#pragma once
#include <stdexcept>
#include <string>

namespace spoofguard::common {

/// Bad input (a file, a key, a value). The message is one line that names the file, the key and
/// what was expected, e.g. "models/x.toml: sensors.A_f: expected -A_f Hurwitz (eigenvalues of A_f
/// with positive real part), got eigenvalue -1". Tools catch it once in main, print it, exit 2.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& key, const std::string& what_expected)
      : std::runtime_error(file + ": " + key + ": " + what_expected), file_(file), key_(key) {}
  const std::string& file() const noexcept { return file_; }
  const std::string& key() const noexcept { return key_; }

 private:
  std::string file_;
  std::string key_;
};

/// An options struct that cannot be used, found by its validate() before any work. It names the
/// field ("SynthesisOptions::sweep_points"), never a command-line flag: the tool that filled the
/// struct translates the field into its flag and exits 2 like bad input.
class InvalidOption : public std::invalid_argument {
 public:
  InvalidOption(const std::string& field, const std::string& what_expected)
      : std::invalid_argument(field + ": " + what_expected), field_(field), expected_(what_expected) {}
  const std::string& field() const noexcept { return field_; }
  const std::string& expected() const noexcept { return expected_; }

 private:
  std::string field_;
  std::string expected_;
};

/// A broken internal invariant: a bug in spoofguard, not a problem with the input. The message says
/// where ("verify/lmi: the block sizes of (27) disagree"). Tools catch it once in main, print
/// "internal error: <what>", exit 3.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Numerical trouble (singular, ill-conditioned, non-finite) detected in a computation; never
/// passed on silently. Tools treat it like bad input (exit 2) unless a check reports it as a result.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace spoofguard::common
