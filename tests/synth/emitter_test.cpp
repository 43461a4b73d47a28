// Tests for synth/src/emitter.cpp and atomic_write.cpp: literal formatting, header and record
// carry bit-identical numbers (random gains on a heading-measuring model), validation, atomic write.
#include "spoofguard/synth/emitter.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "header_literals.hpp"
#include "spoofguard/models/input_error.hpp"
#include "spoofguard/verify/atomic_write.hpp"
#include "spoofguard/verify/gains_record.hpp"

namespace spoofguard::synth {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using test_support::header_literals;
using test_support::record_numbers;
using test_support::same_bits;
using verify::StagedFile;
using verify::write_file_atomically;

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() /
                       ("spoofguard_emitter_test_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  if (!fs::exists(dir)) return names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

// A car-like model whose heading is measured and trusted: C = I_3, Phi = [I_2; 0] (notes.md, the
// configuration Theorem 2 can certify). Built here, not read from a file; dt and A_f are not round.
models::Model heading_model(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.5, 2.0);
  models::Model m;
  m.name = "heading_random";
  m.kind = models::ModelKind::kCarLike;
  m.dt = 0.01 * u(rng);
  m.source = "built/in/emitter_test.toml";
  m.source_sha256 = std::string(64, 'a');
  m.vehicle = {2.5 * u(rng), 1.5 * u(rng), 0.6 * u(rng), u(rng), u(rng)};
  m.has_vehicle = true;
  m.A = Eigen::MatrixXd::Identity(3, 3);
  m.C = Eigen::MatrixXd::Identity(3, 3);
  m.Phi = Eigen::MatrixXd::Zero(3, 2);
  m.Phi(0, 0) = 1.0;
  m.Phi(1, 1) = 1.0;
  m.A_f = Eigen::MatrixXd::Zero(3, 3);
  for (int i = 0; i < 3; ++i) m.A_f(i, i) = 10.0 * u(rng);
  m.alarm = {0.3 * u(rng), 0.1 * u(rng), 3, 17};
  return m;
}

Eigen::MatrixXd random_matrix(std::mt19937_64& rng, int rows, int cols) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd x(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) x(i, j) = g(rng);
  }
  return x;
}
Eigen::MatrixXd random_spd(std::mt19937_64& rng, int p) {
  const Eigen::MatrixXd b = random_matrix(rng, p, p);
  Eigen::MatrixXd k = b * b.transpose() + 0.5 * Eigen::MatrixXd::Identity(p, p);
  return 0.5 * (k + k.transpose());  // exactly symmetric
}

void append(std::vector<double>& out, const Eigen::MatrixXd& x) {
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    for (Eigen::Index j = 0; j < x.cols(); ++j) out.push_back(x(i, j));
  }
}

// ---- format_literal ------------------------------------------------------------------------------

TEST(FormatLiteral, IntegersStayFloatingLiterals) {
  EXPECT_EQ(format_literal(10.0), "10.0");
  EXPECT_EQ(format_literal(0.0), "0.0");
  EXPECT_EQ(format_literal(-3.0), "-3.0");
  EXPECT_EQ(format_literal(1e20), "1e+20");
  EXPECT_EQ(format_literal(1e-5), "1.0000000000000001e-05");
}

TEST(FormatLiteral, SeventeenSignificantDigits) {
  EXPECT_EQ(format_literal(0.1), "0.10000000000000001");
  EXPECT_EQ(format_literal(0.05), "0.050000000000000003");
  char expected[64];
  std::snprintf(expected, sizeof expected, "%.17g", 2.0 / 0.35);
  EXPECT_EQ(format_literal(2.0 / 0.35), expected);
}

TEST(FormatLiteral, NegativeZeroKeepsItsSign) {
  const std::string text = format_literal(-0.0);
  EXPECT_EQ(text, "-0.0");
  EXPECT_TRUE(same_bits(std::strtod(text.c_str(), nullptr), -0.0));
}

TEST(FormatLiteral, RandomDoublesRoundTripBitwise) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> exponent(-300, 300);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  const double specials[] = {std::numeric_limits<double>::min(),
                             std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::max(),
                             -std::numeric_limits<double>::max(),
                             std::nextafter(1.0, 2.0),
                             std::nextafter(0.1, 0.0)};
  for (double x : specials) {
    EXPECT_TRUE(same_bits(std::strtod(format_literal(x).c_str(), nullptr), x)) << x;
  }
  for (int i = 0; i < 20000; ++i) {
    const double x = std::ldexp(mantissa(rng), exponent(rng));
    const std::string text = format_literal(x);
    ASSERT_TRUE(same_bits(std::strtod(text.c_str(), nullptr), x)) << text;
    ASSERT_NE(text.find_first_of(".e"), std::string::npos) << text;
  }
}

TEST(FormatLiteral, NonFiniteIsNumericalError) {
  EXPECT_THROW(format_literal(std::nan("")), models::NumericalError);
  EXPECT_THROW(format_literal(std::numeric_limits<double>::infinity()), models::NumericalError);
}

// ---- bit-identical header and record -----------------------------------------------------------

TEST(Emitter, HeaderAndRecordCarryBitIdenticalNumbersForRandomGains) {
  for (std::uint64_t seed = 1; seed <= 25; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937_64 rng(seed);
    const models::Model model = heading_model(rng);
    const int p = model.p(), m = model.m();
    const Eigen::MatrixXd K = random_spd(rng, p);
    const Eigen::MatrixXd L = random_matrix(rng, m, p);
    const Eigen::MatrixXd Q = random_spd(rng, p);
    const EmittedGains out = render_gains(model, K, L, Q, {"built/in/gains.json", "abc123"});

    // What the runtime object must hold, from the models library directly.
    const models::ObserverMatrices derived = models::derive_observer_matrices(model, K, L, Q);
    std::vector<double> expected{model.dt};
    append(expected, model.A);
    append(expected, model.C);
    append(expected, model.Phi);
    append(expected, model.dt * model.A_f);
    append(expected, derived.correction_gain);
    append(expected, derived.attack_gain);
    append(expected, derived.initial_state_map);
    for (double x : {model.vehicle.wheelbase, model.vehicle.v_max, model.vehicle.delta_max,
                     model.vehicle.k_d, model.vehicle.k_psi, model.alarm.threshold,
                     model.alarm.clear_threshold}) {
      expected.push_back(x);
    }
    expected.push_back(model.alarm.on_steps);
    expected.push_back(model.alarm.off_steps);

    const auto literals = header_literals(out.header_text);
    const nlohmann::json record = nlohmann::json::parse(out.record_text);
    const std::vector<double> numbers = record_numbers(record);
    ASSERT_EQ(literals.size(), expected.size());
    ASSERT_EQ(numbers.size(), expected.size());
    int non_round = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      EXPECT_TRUE(same_bits(literals[i].value, numbers[i]))
          << "field " << i << ": header " << literals[i].text << ", record " << numbers[i];
      EXPECT_TRUE(same_bits(literals[i].value, expected[i]))
          << "field " << i << ": header " << literals[i].text;
      if (literals[i].text.size() > 10) ++non_round;
      // Every literal but the two alarm step counts (int fields) is a floating literal.
      if (i + 2 < expected.size()) {
        EXPECT_NE(literals[i].text.find_first_of(".e"), std::string::npos) << literals[i].text;
      }
    }
    EXPECT_GT(non_round, 20);  // the test exercises numbers that need all 17 digits

    // K, L, Q and xi in the record read back bitwise.
    auto expect_matrix = [&](const nlohmann::json& j, const Eigen::MatrixXd& x, const char* name) {
      ASSERT_EQ(j.size(), static_cast<std::size_t>(x.rows())) << name;
      for (Eigen::Index r = 0; r < x.rows(); ++r) {
        for (Eigen::Index c = 0; c < x.cols(); ++c) {
          EXPECT_TRUE(same_bits(j.at(r).at(c).get<double>(), x(r, c))) << name << r << c;
        }
      }
    };
    expect_matrix(record.at("K"), K, "K");
    expect_matrix(record.at("L"), L, "L");
    expect_matrix(record.at("Q"), Q, "Q");
    expect_matrix(record.at("derived").at("xi"), derived.xi, "xi");
  }
}

TEST(Emitter, RecordLayoutAndProvenance) {
  std::mt19937_64 rng(3);
  const models::Model model = heading_model(rng);
  const EmittedGains out =
      render_gains(model, random_spd(rng, 6), random_matrix(rng, 3, 6), random_spd(rng, 6),
                   {"some/gains.json", "feedbeef"});
  EXPECT_EQ(out.header_filename, "heading_random_gains.hpp");
  EXPECT_EQ(out.record_filename, "heading_random_gains.json");
  const nlohmann::json r = nlohmann::json::parse(out.record_text);
  EXPECT_EQ(r.at("model"), "heading_random");
  for (const char* key : {"dt", "A", "C", "Phi", "A_ft", "correction_gain", "xi", "attack_gain",
                          "initial_state_map"}) {
    EXPECT_TRUE(r.at("derived").contains(key)) << key;
  }
  const nlohmann::json& prov = r.at("provenance");
  EXPECT_EQ(prov.at("generator"), generator_string());
  EXPECT_EQ(prov.at("model_file"), "built/in/emitter_test.toml");
  EXPECT_EQ(prov.at("model_sha256"), std::string(64, 'a'));
  EXPECT_EQ(prov.at("gains_file"), "some/gains.json");
  EXPECT_EQ(prov.at("gains_sha256"), "feedbeef");
  EXPECT_EQ(r.at("alarm").at("on_steps"), 3);
  EXPECT_EQ(r.at("alarm").at("off_steps"), 17);

  const std::string& h = out.header_text;
  EXPECT_EQ(h.rfind("// Generated by " + generator_string() + ". Do not edit.\n", 0), 0u);
  EXPECT_THAT(h, HasSubstr("#pragma once\n#include \"spoofguard/runtime/gains.hpp\"\n"));
  EXPECT_THAT(h, HasSubstr("namespace spoofguard::gains::heading_random {"));
  EXPECT_THAT(h, HasSubstr("inline constexpr int kStates = 3;"));
  EXPECT_THAT(h, HasSubstr("inline constexpr int kOutputs = 3;"));
  EXPECT_THAT(h, HasSubstr("inline constexpr int kAttacks = 2;"));
  EXPECT_THAT(h, HasSubstr("built/in/emitter_test.toml"));
  EXPECT_THAT(h, HasSubstr(std::string(64, 'a')));
  EXPECT_THAT(h, HasSubstr("some/gains.json"));
  EXPECT_THAT(h, HasSubstr("feedbeef"));
  EXPECT_THAT(h, HasSubstr("//   K (6 x 6):"));
}

TEST(Emitter, RecordReadsBackThroughLoadGainsRecord) {
  std::mt19937_64 rng(11);
  const models::Model model = heading_model(rng);
  const Eigen::MatrixXd K = random_spd(rng, 6), L = random_matrix(rng, 3, 6), Q = random_spd(rng, 6);
  const fs::path dir = fresh_dir("readback");
  const WrittenFiles files = write_emitted(render_gains(model, K, L, Q, {}), dir);
  const verify::GainsRecord back = verify::load_gains_record(files.record, model);
  for (Eigen::Index i = 0; i < K.size(); ++i) EXPECT_TRUE(same_bits(back.K(i), K(i)));
  for (Eigen::Index i = 0; i < L.size(); ++i) EXPECT_TRUE(same_bits(back.L(i), L(i)));
  for (Eigen::Index i = 0; i < Q.size(); ++i) EXPECT_TRUE(same_bits(back.Q(i), Q(i)));
  fs::remove_all(dir);
}

TEST(Emitter, CommentsCannotBeBrokenByAPath) {
  std::mt19937_64 rng(5);
  models::Model model = heading_model(rng);
  model.source = "evil\npath\\";
  const EmittedGains out =
      render_gains(model, random_spd(rng, 6), random_matrix(rng, 3, 6), random_spd(rng, 6), {});
  EXPECT_THAT(out.header_text, HasSubstr("\"evil?path\\\"\n"));
  EXPECT_THAT(out.header_text, Not(HasSubstr("\npath")));
}

// ---- validation --------------------------------------------------------------------------------

struct Fixture {
  models::Model model;
  Eigen::MatrixXd K, L, Q;
};
Fixture fixture() {
  std::mt19937_64 rng(42);
  Fixture f{heading_model(rng), {}, {}, {}};
  f.K = random_spd(rng, 6);
  f.L = random_matrix(rng, 3, 6);
  f.Q = random_spd(rng, 6);
  return f;
}

std::string input_error(const Fixture& f, const std::string& key_expected) {
  try {
    render_gains(f.model, f.K, f.L, f.Q, {"g.json", ""});
  } catch (const models::InputError& e) {
    EXPECT_EQ(e.key(), key_expected) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

TEST(Emitter, RejectsNamesThatAreNotUsableIdentifiers) {
  for (const char* name : {"", "a-b", "1abc", "int", "namespace", "std", "x__y", "_Upper", "a b"}) {
    Fixture f = fixture();
    f.model.name = name;
    EXPECT_THAT(input_error(f, "model.name"), HasSubstr("C++ identifier")) << name;
  }
  Fixture f = fixture();
  f.model.name = "_lower_ok2";
  EXPECT_NO_THROW(render_gains(f.model, f.K, f.L, f.Q, {}));
}

TEST(Emitter, RejectsWrongGainShapes) {
  Fixture f = fixture();
  f.K = Eigen::MatrixXd::Identity(5, 5);
  EXPECT_THAT(input_error(f, "K"), HasSubstr("expected 6 x 6, got 5 x 5"));
  f = fixture();
  f.L = f.L.transpose().eval();
  EXPECT_THAT(input_error(f, "L"), HasSubstr("expected 3 x 6, got 6 x 3"));
  f = fixture();
  f.Q = Eigen::MatrixXd::Identity(6, 5);
  EXPECT_THAT(input_error(f, "Q"), HasSubstr("g.json"));
}

TEST(Emitter, RejectsModelWithoutAttackChannels) {
  Fixture f = fixture();
  f.model.Phi = Eigen::MatrixXd::Zero(3, 0);
  EXPECT_THAT(input_error(f, "sensors.Phi"), HasSubstr("attack channel"));
}

TEST(Emitter, SingularOrIndefiniteGainsAreNumericalErrors) {
  Fixture f = fixture();
  f.K = Eigen::MatrixXd::Zero(6, 6);
  EXPECT_THROW(render_gains(f.model, f.K, f.L, f.Q, {}), models::NumericalError);
  f.K = -10.0 * Eigen::MatrixXd::Identity(6, 6);
  EXPECT_THROW(render_gains(f.model, f.K, f.L, f.Q, {}), models::NumericalError);
  f = fixture();
  f.Q = -f.Q;  // Phi_a Phi_a^T + Q indefinite
  EXPECT_THROW(render_gains(f.model, f.K, f.L, f.Q, {}), models::NumericalError);
}

TEST(Emitter, ValuesOutsideFloatRangeAreNumericalErrors) {
  Fixture f = fixture();
  f.L(0, 0) = 1e300;  // correction_gain overflows float: the float header would not compile
  try {
    render_gains(f.model, f.K, f.L, f.Q, {});
    ADD_FAILURE() << "no NumericalError";
  } catch (const models::NumericalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("range of float"));
  }
}

// ---- atomic write ------------------------------------------------------------------------------

TEST(WriteEmitted, WritesBothFilesAndNothingElse) {
  const Fixture f = fixture();
  const EmittedGains out = render_gains(f.model, f.K, f.L, f.Q, {});
  const fs::path dir = fresh_dir("write") / "nested";
  const WrittenFiles files = write_emitted(out, dir);
  EXPECT_EQ(files.header, dir / "heading_random_gains.hpp");
  EXPECT_EQ(files.record, dir / "heading_random_gains.json");
  EXPECT_EQ(read_text(files.header), out.header_text);
  EXPECT_EQ(read_text(files.record), out.record_text);
  EXPECT_EQ(listing(dir),
            (std::vector<std::string>{"heading_random_gains.hpp", "heading_random_gains.json"}));
  // Overwriting replaces the contents, still without temporaries.
  EmittedGains changed = out;
  changed.header_text = "// changed\n";
  write_emitted(changed, dir);
  EXPECT_EQ(read_text(files.header), "// changed\n");
  EXPECT_EQ(listing(dir).size(), 2u);
  fs::remove_all(dir.parent_path());
}

TEST(WriteEmitted, HeaderOnly) {
  const Fixture f = fixture();
  const fs::path dir = fresh_dir("header_only");
  const WrittenFiles files = write_emitted(render_gains(f.model, f.K, f.L, f.Q, {}), dir, true);
  EXPECT_TRUE(files.record.empty());
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"heading_random_gains.hpp"}));
  fs::remove_all(dir);
}

TEST(WriteEmitted, UnwritableDirectoryIsInputErrorAndLeavesNothing) {
  const Fixture f = fixture();
  const EmittedGains out = render_gains(f.model, f.K, f.L, f.Q, {});
  const fs::path base = fresh_dir("unwritable");
  fs::create_directories(base);
  const fs::path blocker = base / "a_file";
  std::ofstream(blocker) << "x";
  try {
    write_emitted(out, blocker);  // --out names a regular file
    ADD_FAILURE() << "no InputError";
  } catch (const models::InputError& e) {
    EXPECT_EQ(e.key(), "--out");
    EXPECT_THAT(e.what(), HasSubstr("a_file"));
  }
  try {
    write_emitted(out, blocker / "sub");  // cannot be created
    ADD_FAILURE() << "no InputError";
  } catch (const models::InputError& e) {
    EXPECT_EQ(e.key(), "--out");
  }
  EXPECT_EQ(listing(base), (std::vector<std::string>{"a_file"}));
  fs::remove_all(base);
}

TEST(WriteEmitted, StagedFileIsRemovedUnlessCommitted) {
  const fs::path dir = fresh_dir("staged");
  fs::create_directories(dir);
  {
    StagedFile staged(dir / "target.txt", "contents");
    EXPECT_EQ(listing(dir).size(), 1u);  // the temporary, under a hidden name
    EXPECT_FALSE(fs::exists(dir / "target.txt"));
  }
  EXPECT_TRUE(listing(dir).empty());
  write_file_atomically(dir / "target.txt", "contents");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"target.txt"}));
  EXPECT_EQ(read_text(dir / "target.txt"), "contents");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spoofguard::synth
