// Tests for codegen/src/emitter.cpp and atomic_write.cpp: literal formatting, header and record
// carry bit-identical numbers (random gains on a heading-measuring model), the synthesis provenance
// (spoofguard-synth's outputs, CERTIFIED or NOT), validation, atomic write.
#include "spoofguard/codegen/emitter.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <utility>
#include <vector>

#include "emitter_fixtures.hpp"
#include "header_literals.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/common/sha256.hpp"
#include "spoofguard/common/atomic_write.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/models/runtime_gains.hpp"

namespace spoofguard::codegen {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using test_support::example_synthesis;
using test_support::header_literals;
using test_support::heading_model;
using test_support::random_matrix;
using test_support::random_spd;
using test_support::record_numbers;
using test_support::same_bits;
using common::StagedFile;
using common::write_file_atomically;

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

void append(std::vector<double>& out, const Eigen::MatrixXd& x) {
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    for (Eigen::Index j = 0; j < x.cols(); ++j) out.push_back(x(i, j));
  }
}

// ---- format_literal ------------------------------------------------------------------------------

TEST(FormatLiteral, IntegersStayFloatingLiterals) {
  EXPECT_EQ(codegen::format_literal(10.0), "10.0");
  EXPECT_EQ(codegen::format_literal(0.0), "0.0");
  EXPECT_EQ(codegen::format_literal(-3.0), "-3.0");
  EXPECT_EQ(codegen::format_literal(1e20), "1e+20");
  EXPECT_EQ(codegen::format_literal(1e-5), "1.0000000000000001e-05");
}

TEST(FormatLiteral, SeventeenSignificantDigits) {
  EXPECT_EQ(codegen::format_literal(0.1), "0.10000000000000001");
  EXPECT_EQ(codegen::format_literal(0.05), "0.050000000000000003");
  char expected[64];
  std::snprintf(expected, sizeof expected, "%.17g", 2.0 / 0.35);
  EXPECT_EQ(codegen::format_literal(2.0 / 0.35), expected);
}

TEST(FormatLiteral, NegativeZeroKeepsItsSign) {
  const std::string text = codegen::format_literal(-0.0);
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
    EXPECT_TRUE(same_bits(std::strtod(codegen::format_literal(x).c_str(), nullptr), x)) << x;
  }
  for (int i = 0; i < 20000; ++i) {
    const double x = std::ldexp(mantissa(rng), exponent(rng));
    const std::string text = codegen::format_literal(x);
    ASSERT_TRUE(same_bits(std::strtod(text.c_str(), nullptr), x)) << text;
    ASSERT_NE(text.find_first_of(".e"), std::string::npos) << text;
  }
}

TEST(FormatLiteral, NonFiniteIsNumericalError) {
  EXPECT_THROW(codegen::format_literal(std::nan("")), common::NumericalError);
  EXPECT_THROW(codegen::format_literal(std::numeric_limits<double>::infinity()), common::NumericalError);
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
    const codegen::EmittedGains out = codegen::render_gains(model, K, L, Q, {"built/in/gains.json", "abc123"});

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

// The header's kGains and the run-time mapping the simulator and the verifier use
// (models::make_runtime_gains) are the same doubles: the header is printed from that mapping's data.
TEST(Emitter, HeaderHoldsWhatMakeRuntimeGainsGives) {
  for (std::uint64_t seed = 31; seed <= 35; ++seed) {
    std::mt19937_64 rng(seed);
    const models::Model model = heading_model(rng);
    const Eigen::MatrixXd K = random_spd(rng, model.p());
    const Eigen::MatrixXd L = random_matrix(rng, model.m(), model.p());
    const Eigen::MatrixXd Q = random_spd(rng, model.p());
    const codegen::EmittedGains out = codegen::render_gains(model, K, L, Q, {});
    const auto runtime_gains = models::make_runtime_gains<double, 3, 3, 2>(
        model, models::derive_observer_matrices(model, K, L, Q));
    const std::vector<double> object = test_support::gains_numbers(runtime_gains);
    const auto literals = header_literals(out.header_text);
    ASSERT_EQ(literals.size(), object.size());
    for (std::size_t i = 0; i < object.size(); ++i) {
      EXPECT_TRUE(same_bits(literals[i].value, object[i])) << "seed " << seed << " field " << i << ": " << literals[i].text;
    }
  }
}

TEST(RuntimeGains, SizeMismatchIsAnInternalError) {
  std::mt19937_64 rng(5);
  const models::Model model = heading_model(rng);
  models::ObserverMatrices matrices = models::derive_observer_matrices(
      model, random_spd(rng, model.p()), random_matrix(rng, model.m(), model.p()), random_spd(rng, model.p()));
  matrices.initial_state_map = Eigen::MatrixXd::Zero(2, 3);
  try {
    models::make_runtime_gains<double, 3, 3, 2>(model, matrices);
    FAIL() << "no common::InternalError";
  } catch (const common::InternalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("initial_state_map is 2 x 3, runtime::Gains holds 3 x 3"));
  }
}

TEST(Emitter, RecordLayoutAndProvenance) {
  std::mt19937_64 rng(3);
  const models::Model model = heading_model(rng);
  const codegen::EmittedGains out =
      codegen::render_gains(model, random_spd(rng, 6), random_matrix(rng, 3, 6), random_spd(rng, 6),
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
  EXPECT_EQ(prov.at("generator"), codegen::generator_string());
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
  // The model's SHA-256 as a constexpr value; spoofguard-emit verifies nothing, so its header
  // claims no certificate.
  EXPECT_THAT(h, HasSubstr("\ninline constexpr char kModelSha256[] = \"" + std::string(64, 'a') + "\";\n"));
  for (const char* claim :
       {"kCertified", "kCertifiedByTheorem2", "kAlphaConditionHolds", "kCertifiedByTheoremR", "kCertificates"}) {
    EXPECT_THAT(h, Not(HasSubstr(claim))) << claim;
  }
}

TEST(Emitter, RecordReadsBackThroughLoadGainsRecord) {
  std::mt19937_64 rng(11);
  const models::Model model = heading_model(rng);
  const Eigen::MatrixXd K = random_spd(rng, 6), L = random_matrix(rng, 3, 6), Q = random_spd(rng, 6);
  const fs::path dir = fresh_dir("readback");
  const codegen::WrittenFiles files = codegen::write_emitted(codegen::render_gains(model, K, L, Q, {}), dir);
  const models::GainsRecord back = models::load_gains_record(files.record, model);
  for (Eigen::Index i = 0; i < K.size(); ++i) EXPECT_TRUE(same_bits(back.K(i), K(i)));
  for (Eigen::Index i = 0; i < L.size(); ++i) EXPECT_TRUE(same_bits(back.L(i), L(i)));
  for (Eigen::Index i = 0; i < Q.size(); ++i) EXPECT_TRUE(same_bits(back.Q(i), Q(i)));
  fs::remove_all(dir);
}

TEST(Emitter, CommentsCannotBeBrokenByAPath) {
  std::mt19937_64 rng(5);
  models::Model model = heading_model(rng);
  model.source = "evil\npath\\";
  const codegen::EmittedGains out =
      codegen::render_gains(model, random_spd(rng, 6), random_matrix(rng, 3, 6), random_spd(rng, 6), {});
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
    codegen::render_gains(f.model, f.K, f.L, f.Q, {"g.json", ""});
  } catch (const common::InputError& e) {
    EXPECT_EQ(e.key(), key_expected) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no common::InputError";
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
  const codegen::EmittedGains usable = codegen::render_gains(f.model, f.K, f.L, f.Q, {});
  EXPECT_EQ(usable.header_filename, "_lower_ok2_gains.hpp");
  EXPECT_EQ(usable.record_filename, "_lower_ok2_gains.json");
  EXPECT_THAT(usable.header_text, HasSubstr("namespace spoofguard::gains::_lower_ok2 {"));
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
  EXPECT_THROW(codegen::render_gains(f.model, f.K, f.L, f.Q, {}), common::NumericalError);
  f.K = -10.0 * Eigen::MatrixXd::Identity(6, 6);
  EXPECT_THROW(codegen::render_gains(f.model, f.K, f.L, f.Q, {}), common::NumericalError);
  f = fixture();
  f.Q = -f.Q;  // Phi_a Phi_a^T + Q indefinite
  EXPECT_THROW(codegen::render_gains(f.model, f.K, f.L, f.Q, {}), common::NumericalError);
}

TEST(Emitter, ValuesOutsideFloatRangeAreNumericalErrors) {
  Fixture f = fixture();
  f.L(0, 0) = 1e300;  // correction_gain overflows float: the float header would not compile
  try {
    codegen::render_gains(f.model, f.K, f.L, f.Q, {});
    ADD_FAILURE() << "no common::NumericalError";
  } catch (const common::NumericalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("range of float"));
  }
}

TEST(Emitter, ModelSha256IsEmptyForAModelBuiltInMemoryAndMustBeHex) {
  Fixture f = fixture();
  f.model.source_sha256.clear();
  EXPECT_THAT(codegen::render_gains(f.model, f.K, f.L, f.Q, {}).header_text,
              HasSubstr("\ninline constexpr char kModelSha256[] = \"\";\n"));
  f.model.source_sha256 = "abc\"; int x = 1; //";  // never from a file: a bug, not bad input
  EXPECT_THROW(codegen::render_gains(f.model, f.K, f.L, f.Q, {}), common::InternalError);
}

// ---- synthesis provenance (spoofguard-synth's outputs) ------------------------------------------

struct SynthCase {
  models::Model model;
  Eigen::MatrixXd K, L, Q;
  codegen::SynthesisProvenance synthesis;
  codegen::EmittedGains out;
};
SynthCase synth_case(std::uint64_t seed, bool certified, const std::string& scalar = "double") {
  std::mt19937_64 rng(seed);
  SynthCase c{heading_model(rng), {}, {}, {}, {}, {}};
  c.K = random_spd(rng, 6);
  c.L = random_matrix(rng, 3, 6);
  c.Q = random_spd(rng, 6);
  c.synthesis = example_synthesis(rng, certified, scalar, certified ? "ipopt" : "nlopt");
  c.out = codegen::render_gains(c.model, c.K, c.L, c.Q, {{}, {}, c.synthesis});
  return c;
}

// The lines of a text, without their newlines.
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(EmitterSynthesis, CertifiedHeaderNamesSynthAndEveryProvenanceItem) {
  const SynthCase c = synth_case(21, true);
  const std::string& h = c.out.header_text;
  const codegen::SynthesisProvenance& s = c.synthesis;
  const auto lines = lines_of(h);
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines[0], "// Generated by " + synth_generator_string() + ". Do not edit.");
  EXPECT_EQ(codegen::synth_generator_string().rfind("spoofguard-synth ", 0), 0u);
  EXPECT_THAT(h, Not(HasSubstr("NOT CERTIFIED")));
  EXPECT_THAT(h, Not(HasSubstr("spoofguard-emit")));
  EXPECT_THAT(h, HasSubstr("//   tool:           " + synth_generator_string() + "\n"));
  EXPECT_THAT(h, HasSubstr("//   model file:     \"built/in/emitter_test.toml\"\n"));
  EXPECT_THAT(h, HasSubstr("//   model sha256:   " + std::string(64, 'a') + "\n"));
  EXPECT_THAT(h, HasSubstr("//   solver:         ipopt\n"));
  EXPECT_THAT(h, HasSubstr("//   scalar:         double "));
  EXPECT_THAT(h, HasSubstr("//   certified:      yes\n"));
  EXPECT_THAT(h, HasSubstr("//   margin t:       " + format_literal(s.margin) + " "));
  EXPECT_THAT(h, HasSubstr("//   alpha_min:      " + format_literal(s.alpha_min) + " "));
  EXPECT_THAT(h, HasSubstr("//   epsilon1:       " + format_literal(s.epsilon1) + "\n"));
  EXPECT_THAT(h, HasSubstr("//   epsilon2:       " + format_literal(s.epsilon2) + "\n"));
  EXPECT_THAT(h, HasSubstr("//   nu:             " + format_literal(s.nu) + "\n"));
  EXPECT_THAT(h, HasSubstr("//   rho:            " + format_literal(s.rho) + "\n"));
  EXPECT_THAT(h, HasSubstr("//   beta:           " + format_literal(s.beta) + "\n"));
  EXPECT_THAT(h, HasSubstr("//   eta:            " + format_literal(s.eta) + "\n"));
  EXPECT_THAT(h, HasSubstr("//   constants:      " + s.constant_sources + "\n"));
  EXPECT_THAT(h, HasSubstr("//   normalization:  " + s.normalization + "\n"));
  EXPECT_THAT(h, Not(HasSubstr("gains file")));  // searched, not read from a record
  EXPECT_THAT(h, HasSubstr("//   K (6 x 6):"));
  EXPECT_THAT(h, HasSubstr("#pragma once\n"));
  EXPECT_THAT(h, HasSubstr("namespace spoofguard::gains::heading_random {"));
  EXPECT_THAT(h, HasSubstr("\ninline constexpr bool kCertified = true;\n"));
  EXPECT_THAT(h, HasSubstr("\ninline constexpr bool kCertifiedByTheorem2 = true;\n"));
  EXPECT_THAT(h, HasSubstr("\ninline constexpr bool kAlphaConditionHolds = true;\n"));
  EXPECT_THAT(h, HasSubstr("\ninline constexpr char kModelSha256[] = \"" + std::string(64, 'a') + "\";\n"));
  EXPECT_THAT(h, HasSubstr("\nusing Scalar = double;\n"));
  EXPECT_THAT(h, HasSubstr("template <typename Scalar>\ninline constexpr GainsType<Scalar> kGains = {"));
}

TEST(EmitterSynthesis, NotCertifiedExactlyWhenNotCertified) {
  for (const bool certified : {true, false}) {
    for (const char* scalar : {"double", "float"}) {
      SCOPED_TRACE(std::string(certified ? "certified " : "not certified ") + scalar);
      const SynthCase c = synth_case(22, certified, scalar);
      const std::string& h = c.out.header_text;
      const auto lines = lines_of(h);
      ASSERT_GE(lines.size(), 2u);
      EXPECT_EQ(h.find("NOT CERTIFIED") != std::string::npos, !certified);
      EXPECT_EQ(c.out.record_text.find("NOT CERTIFIED"), std::string::npos);
      EXPECT_THAT(h, HasSubstr(std::string("\ninline constexpr bool kCertified = ") +
                               (certified ? "true" : "false") + ";\n"));
      EXPECT_THAT(h, HasSubstr(std::string("\nusing Scalar = ") + scalar + ";\n"));
      EXPECT_THAT(h, HasSubstr(std::string("\ninline constexpr bool kCertifiedByTheorem2 = ") +
                               (certified ? "true" : "false") + ";\n"));
      if (!certified) {
        // Right below the generator line, where nobody can miss it.
        EXPECT_EQ(lines[1], "// NOT CERTIFIED: " + c.synthesis.not_certified_reason);
        EXPECT_THAT(h, HasSubstr("//   certified:      NO (" + c.synthesis.not_certified_reason + ")\n"));
      } else {
        EXPECT_THAT(lines[1], Not(HasSubstr("CERTIFIED")));
      }
      const nlohmann::json r = nlohmann::json::parse(c.out.record_text);
      EXPECT_EQ(r.at("certified"), certified);
      EXPECT_EQ(r.at("provenance").at("certified"), certified);
      EXPECT_EQ(r.at("provenance").contains("not_certified_reason"), !certified);
      if (!certified) {
        EXPECT_EQ(r.at("provenance").at("not_certified_reason"), c.synthesis.not_certified_reason);
      }
      EXPECT_EQ(r.at("scalar"), scalar);
    }
  }
}

TEST(EmitterSynthesis, ReasonCannotBreakTheCommentAndMissingReasonIsSaid) {
  std::mt19937_64 rng(23);
  const models::Model model = heading_model(rng);
  const Eigen::MatrixXd K = random_spd(rng, 6), L = random_matrix(rng, 3, 6), Q = random_spd(rng, 6);
  codegen::SynthesisProvenance s = example_synthesis(rng, false);
  s.not_certified_reason = "first\nsecond";
  s.constant_sources = "a\rb";
  const std::string h = codegen::render_gains(model, K, L, Q, {{}, {}, s}).header_text;
  EXPECT_EQ(lines_of(h)[1], "// NOT CERTIFIED: first?second");
  EXPECT_THAT(h, Not(HasSubstr("\nsecond")));
  EXPECT_THAT(h, HasSubstr("//   constants:      a?b\n"));
  s.not_certified_reason.clear();
  EXPECT_EQ(lines_of(codegen::render_gains(model, K, L, Q, {{}, {}, s}).header_text)[1],
            "// NOT CERTIFIED: (no reason given)");
}

// The header's opening says which certificate decided: with certified_by, its theorems and only the
// checks they require (a Theorem R record fails (27) and is still certified); without, every check.
TEST(EmitterSynthesis, TheOpeningNamesTheCertificateThatDecided) {
  std::mt19937_64 rng(27);
  const models::Model model = heading_model(rng);
  const Eigen::MatrixXd K = random_spd(rng, 6), L = random_matrix(rng, 3, 6), Q = random_spd(rng, 6);
  codegen::SynthesisProvenance s = example_synthesis(rng, true);
  const std::vector<std::string> plain = lines_of(codegen::render_gains(model, K, L, Q, {{}, {}, s}).header_text);
  EXPECT_THAT(plain[1], HasSubstr("searched for LMI (27)"));
  EXPECT_EQ(plain[2], "// and certified: every check of spoofguard-verify passed on the record.");
  s.certified_by = "Theorem R (docs/math.md 10) for the realizable (22); not Theorem 2";
  const std::vector<std::string> theorem_r = lines_of(codegen::render_gains(model, K, L, Q, {{}, {}, s}).header_text);
  EXPECT_THAT(theorem_r[1], HasSubstr("for spoofguard::runtime, certified by"));
  EXPECT_EQ(theorem_r[2], "// Theorem R (docs/math.md 10) for the realizable (22); not Theorem 2");
  EXPECT_EQ(theorem_r[3], "// (every check of spoofguard-verify this certificate requires passed on the record).");
  for (std::size_t i = 0; i < 4; ++i) EXPECT_THAT(theorem_r[i], Not(HasSubstr("LMI (27)"))) << i;
  for (const std::string& line : theorem_r) EXPECT_THAT(line, Not(HasSubstr("every check of spoofguard-verify passed")));
  s.certified = false;
  s.not_certified_reason = "verify failed: lmi fail";
  const std::vector<std::string> refused = lines_of(codegen::render_gains(model, K, L, Q, {{}, {}, s}).header_text);
  EXPECT_EQ(refused[1], "// NOT CERTIFIED: verify failed: lmi fail");
  EXPECT_THAT(refused[2], HasSubstr("for spoofguard::runtime, searched for"));
  EXPECT_EQ(refused[4], "// and NOT certified: spoofguard-verify does not accept them (see above).");
}

TEST(EmitterSynthesis, RecordCarriesTheConstantsBitwise) {
  for (std::uint64_t seed = 30; seed < 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SynthCase c = synth_case(seed, seed % 2 == 0, seed % 3 == 0 ? "float" : "double");
    const codegen::SynthesisProvenance& s = c.synthesis;
    const nlohmann::json r = nlohmann::json::parse(c.out.record_text);
    const std::pair<const char*, double> numbers[] = {
        {"epsilon1", s.epsilon1}, {"epsilon2", s.epsilon2}, {"nu", s.nu},
        {"rho", s.rho},           {"beta", s.beta},         {"eta", s.eta},
        {"t", s.margin},          {"alpha_min", s.alpha_min}};
    for (const auto& [key, value] : numbers) {
      ASSERT_TRUE(r.contains(key)) << key;
      ASSERT_TRUE(r.at(key).is_number_float()) << key;
      EXPECT_TRUE(same_bits(r.at(key).get<double>(), value)) << key << " " << r.at(key);
    }
    EXPECT_EQ(r.at("solver"), s.solver);
    EXPECT_EQ(r.at("scalar"), s.scalar);
    EXPECT_EQ(r.at("certified"), s.certified);
    const nlohmann::json& prov = r.at("provenance");
    EXPECT_EQ(prov.at("generator"), codegen::synth_generator_string());
    EXPECT_EQ(prov.at("certified"), s.certified);
    EXPECT_EQ(prov.at("solver"), s.solver);
    EXPECT_EQ(prov.at("scalar"), s.scalar);
    EXPECT_EQ(prov.at("constant_sources"), s.constant_sources);
    EXPECT_EQ(prov.at("normalization"), s.normalization);
    EXPECT_EQ(prov.at("model_file"), "built/in/emitter_test.toml");
    EXPECT_EQ(prov.at("model_sha256"), std::string(64, 'a'));
    EXPECT_FALSE(prov.contains("gains_file"));

    // The kGains literals and the derived numbers of the record are still bit-identical.
    const auto literals = header_literals(c.out.header_text);
    const std::vector<double> from_record = record_numbers(r);
    ASSERT_EQ(literals.size(), from_record.size());
    for (std::size_t i = 0; i < literals.size(); ++i) {
      EXPECT_TRUE(same_bits(literals[i].value, from_record[i])) << i << ": " << literals[i].text;
    }
  }
}

TEST(EmitterSynthesis, ParseGainsRecordGivesBackGainsAndConstantsExactly) {
  for (std::uint64_t seed = 40; seed < 50; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SynthCase c = synth_case(seed, seed % 2 == 1);
    const models::GainsRecord back =
        models::parse_gains_record(c.out.record_text, "about/to/write.json", c.model);
    EXPECT_EQ(back.model_name, c.model.name);
    EXPECT_EQ(back.source, fs::path("about/to/write.json"));
    EXPECT_EQ(back.source_sha256, common::sha256_hex(c.out.record_text));
    for (Eigen::Index i = 0; i < c.K.size(); ++i) EXPECT_TRUE(same_bits(back.K(i), c.K(i)));
    for (Eigen::Index i = 0; i < c.L.size(); ++i) EXPECT_TRUE(same_bits(back.L(i), c.L(i)));
    for (Eigen::Index i = 0; i < c.Q.size(); ++i) EXPECT_TRUE(same_bits(back.Q(i), c.Q(i)));
    const codegen::SynthesisProvenance& s = c.synthesis;
    const std::pair<std::optional<double>, double> constants[] = {
        {back.epsilon1, s.epsilon1}, {back.epsilon2, s.epsilon2}, {back.nu, s.nu},
        {back.rho, s.rho},           {back.beta, s.beta},         {back.eta, s.eta}};
    for (const auto& [read, written] : constants) {
      ASSERT_TRUE(read.has_value());
      EXPECT_TRUE(same_bits(*read, written)) << *read << " vs " << written;
    }
  }
  // Without synthesis provenance the record has no constants, as before.
  const SynthCase c = synth_case(50, true);
  const models::GainsRecord plain = models::parse_gains_record(
      codegen::render_gains(c.model, c.K, c.L, c.Q, {}).record_text, "plain.json", c.model);
  EXPECT_FALSE(plain.epsilon1 || plain.epsilon2 || plain.nu || plain.rho || plain.beta || plain.eta);
}

TEST(EmitterSynthesis, WithoutSynthesisTheEmitOutputsAreUnchanged) {
  const SynthCase c = synth_case(24, true);
  const codegen::EmittedGains plain = codegen::render_gains(c.model, c.K, c.L, c.Q, {"g.json", "abc"});
  EXPECT_EQ(plain.header_text.rfind("// Generated by " + generator_string() + ". Do not edit.\n", 0), 0u);
  EXPECT_THAT(plain.header_text, Not(HasSubstr("kCertified")));
  EXPECT_THAT(plain.header_text, Not(HasSubstr("using Scalar")));
  EXPECT_THAT(plain.header_text, Not(HasSubstr("spoofguard-synth")));
  EXPECT_THAT(plain.header_text, Not(HasSubstr("CERTIFIED")));
  const nlohmann::json r = nlohmann::json::parse(plain.record_text);
  for (const char* key : {"certified", "solver", "scalar", "epsilon1", "epsilon2", "nu", "rho",
                          "beta", "eta", "t", "alpha_min"}) {
    EXPECT_FALSE(r.contains(key)) << key;
  }
  EXPECT_EQ(r.at("provenance").at("verified"), false);
  EXPECT_FALSE(r.at("provenance").contains("certified"));
  // The data part of the header is the same with and without synthesis provenance.
  const std::string data = "template <typename Scalar>\nusing GainsType";
  const std::size_t a = plain.header_text.find(data), b = c.out.header_text.find(data);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  EXPECT_EQ(plain.header_text.substr(a), c.out.header_text.substr(b));
}

TEST(EmitterSynthesis, MarginAndAlphaMinNotMeasuredAreNull) {
  std::mt19937_64 rng(26);
  const models::Model model = heading_model(rng);
  const Eigen::MatrixXd K = random_spd(rng, 6), L = random_matrix(rng, 3, 6), Q = random_spd(rng, 6);
  codegen::SynthesisProvenance s = example_synthesis(rng, true);
  s.margin = std::nan("");  // a draft rendered before verify measured them
  s.alpha_min = std::numeric_limits<double>::infinity();
  const codegen::EmittedGains out = codegen::render_gains(model, K, L, Q, {{}, {}, s});
  EXPECT_THAT(out.header_text, HasSubstr("//   margin t:       not finite (nan)"));
  EXPECT_THAT(out.header_text, HasSubstr("//   alpha_min:      not finite (inf)"));
  const nlohmann::json r = nlohmann::json::parse(out.record_text);
  EXPECT_TRUE(r.at("t").is_null());
  EXPECT_TRUE(r.at("alpha_min").is_null());
  const models::GainsRecord back = models::parse_gains_record(out.record_text, "draft.json", model);
  EXPECT_TRUE(same_bits(*back.nu, s.nu));
}

TEST(EmitterSynthesis, RejectsUnknownSolverOrScalarAndUnusableNumbers) {
  std::mt19937_64 rng(25);
  const models::Model model = heading_model(rng);
  const Eigen::MatrixXd K = random_spd(rng, 6), L = random_matrix(rng, 3, 6), Q = random_spd(rng, 6);
  const codegen::SynthesisProvenance good = example_synthesis(rng, true);
  auto input_key = [&](const codegen::SynthesisProvenance& s) -> std::string {
    try {
      codegen::render_gains(model, K, L, Q, {{}, {}, s});
    } catch (const common::InputError& e) {
      return e.key() + ": " + e.what();
    }
    return "no common::InputError";
  };
  codegen::SynthesisProvenance s = good;
  s.scalar = "float; int injected";  // rendered as code: only the two names are accepted
  EXPECT_THAT(input_key(s), HasSubstr("synthesis.scalar: "));
  s = good;
  s.scalar = "long double";
  EXPECT_THAT(input_key(s), HasSubstr("expected \"double\" or \"float\", got \"long double\""));
  s = good;
  s.solver = "csdp";
  EXPECT_THAT(input_key(s), HasSubstr("synthesis.solver: "));

  auto numerical = [&](const codegen::SynthesisProvenance& bad) -> std::string {
    try {
      codegen::render_gains(model, K, L, Q, {{}, {}, bad});
    } catch (const common::NumericalError& e) {
      return e.what();
    }
    return "no common::NumericalError";
  };
  s = good;
  s.nu = 0.0;  // models::parse_gains_record requires multipliers > 0
  EXPECT_THAT(numerical(s), HasSubstr("synthesis.nu: expected a finite number > 0"));
  s = good;
  s.epsilon2 = -1.0;
  EXPECT_THAT(numerical(s), HasSubstr("synthesis.epsilon2"));
  s = good;
  s.rho = std::nan("");
  EXPECT_THAT(numerical(s), HasSubstr("synthesis.rho: expected a finite number"));
  s = good;
  s.rho = -10.0;  // a constant may be negative (the paper's declared rho)
  const codegen::EmittedGains negative_rho = codegen::render_gains(model, K, L, Q, {{}, {}, s});
  const nlohmann::json record = nlohmann::json::parse(negative_rho.record_text);
  std::vector<double> rhos;  // the record carries the constant as given, wherever its provenance holds it
  const std::function<void(const nlohmann::json&)> collect = [&](const nlohmann::json& node) {
    if (!node.is_object()) return;
    for (const auto& item : node.items()) {
      if (item.key() == "rho" && item.value().is_number()) rhos.push_back(item.value().get<double>());
      collect(item.value());
    }
  };
  collect(record);
  EXPECT_EQ(rhos, std::vector<double>{-10.0}) << negative_rho.record_text;
}

// ---- atomic write ------------------------------------------------------------------------------

TEST(WriteEmitted, WritesBothFilesAndNothingElse) {
  const Fixture f = fixture();
  const codegen::EmittedGains out = codegen::render_gains(f.model, f.K, f.L, f.Q, {});
  const fs::path dir = fresh_dir("write") / "nested";
  const codegen::WrittenFiles files = codegen::write_emitted(out, dir);
  EXPECT_EQ(files.header, dir / "heading_random_gains.hpp");
  EXPECT_EQ(files.record, dir / "heading_random_gains.json");
  EXPECT_EQ(read_text(files.header), out.header_text);
  EXPECT_EQ(read_text(files.record), out.record_text);
  EXPECT_EQ(listing(dir),
            (std::vector<std::string>{"heading_random_gains.hpp", "heading_random_gains.json"}));
  // Overwriting replaces the contents, still without temporaries.
  codegen::EmittedGains changed = out;
  changed.header_text = "// changed\n";
  codegen::write_emitted(changed, dir);
  EXPECT_EQ(read_text(files.header), "// changed\n");
  EXPECT_EQ(listing(dir).size(), 2u);
  fs::remove_all(dir.parent_path());
}

TEST(WriteEmitted, HeaderOnly) {
  const Fixture f = fixture();
  const fs::path dir = fresh_dir("header_only");
  const codegen::WrittenFiles files = codegen::write_emitted(codegen::render_gains(f.model, f.K, f.L, f.Q, {}), dir, true);
  EXPECT_TRUE(files.record.empty());
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"heading_random_gains.hpp"}));
  fs::remove_all(dir);
}

TEST(WriteEmitted, UnwritableDirectoryIsInputErrorAndLeavesNothing) {
  const Fixture f = fixture();
  const codegen::EmittedGains out = codegen::render_gains(f.model, f.K, f.L, f.Q, {});
  const fs::path base = fresh_dir("unwritable");
  fs::create_directories(base);
  const fs::path blocker = base / "a_file";
  std::ofstream(blocker) << "x";
  try {
    codegen::write_emitted(out, blocker);  // --out names a regular file
    ADD_FAILURE() << "no common::InputError";
  } catch (const common::InputError& e) {
    EXPECT_EQ(e.key(), "out_dir");
    EXPECT_THAT(e.what(), HasSubstr("a_file"));
  }
  try {
    codegen::write_emitted(out, blocker / "sub");  // cannot be created
    ADD_FAILURE() << "no common::InputError";
  } catch (const common::InputError& e) {
    EXPECT_EQ(e.key(), "out_dir");
  }
  EXPECT_EQ(listing(base), (std::vector<std::string>{"a_file"}));
  fs::remove_all(base);
}

TEST(WriteEmitted, StagedFileIsRemovedUnlessCommitted) {
  const fs::path dir = fresh_dir("staged");
  fs::create_directories(dir);
  {
    common::StagedFile staged(dir / "target.txt", "contents", "out_dir");
    EXPECT_EQ(listing(dir).size(), 1u);  // the temporary, under a hidden name
    EXPECT_FALSE(fs::exists(dir / "target.txt"));
  }
  EXPECT_TRUE(listing(dir).empty());
  common::write_file_atomically(dir / "target.txt", "contents", "out_dir");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"target.txt"}));
  EXPECT_EQ(read_text(dir / "target.txt"), "contents");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spoofguard::codegen
