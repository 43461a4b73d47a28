// Model files: the paper's model parsed against the paper's printed values, and bad files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/common/sha256.hpp"

namespace sm = spoofguard::models;
using ::testing::EndsWith;
using ::testing::HasSubstr;

namespace {

const std::filesystem::path kSource = SPOOFGUARD_SOURCE_DIR;

std::string load_error(const std::filesystem::path& file) {
  try {
    sm::load_model(file);
  } catch (const spoofguard::common::InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG EXCEPTION TYPE: ") + e.what();
  }
  return "NO ERROR";
}

std::string parse_error(const std::string& text) {
  try {
    sm::parse_model(text, "inline.toml");
  } catch (const spoofguard::common::InputError& e) {
    return e.what();
  }
  return "NO ERROR";
}

}  // namespace

TEST(ModelFile, PaperModelMatchesPaperValues) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_paper.toml");
  EXPECT_EQ(m.name, "car_like_paper");
  EXPECT_EQ(m.kind, sm::ModelKind::kCarLike);
  EXPECT_DOUBLE_EQ(m.dt, 0.05);                       // docs/math.md 3.5: authors' code
  EXPECT_DOUBLE_EQ(m.vehicle.wheelbase, 3.0);         // (38) l = 3 m
  EXPECT_DOUBLE_EQ(m.vehicle.v_max, 2.0);             // (38) v_max = 2 m/s
  EXPECT_DOUBLE_EQ(m.vehicle.k_d, 2.0);               // (38)
  EXPECT_DOUBLE_EQ(m.vehicle.k_psi, 2.0);             // (38)
  EXPECT_DOUBLE_EQ(m.vehicle.delta_max, M_PI / 5.0);  // Assumption 2
  EXPECT_TRUE(m.has_vehicle);
  ASSERT_EQ(m.n(), 3);
  ASSERT_EQ(m.m(), 2);
  ASSERT_EQ(m.q(), 2);
  ASSERT_EQ(m.p(), 5);
  EXPECT_EQ(m.A, Eigen::Matrix3d::Identity());
  Eigen::MatrixXd C(2, 3);  // (37)
  C << 1, 0, 0, 0, 1, 0;
  EXPECT_EQ(m.C, C);
  EXPECT_EQ(m.Phi, Eigen::Matrix2d::Identity());       // Phi = I_2
  EXPECT_EQ(m.A_f, 10.0 * Eigen::Matrix2d::Identity()); // docs/math.md 3.5
  ASSERT_TRUE(m.assumption3.rho && m.assumption3.beta && m.assumption3.eta);
  EXPECT_DOUBLE_EQ(*m.assumption3.rho, -10.0);  // the paper's declared (invalid) value
  EXPECT_DOUBLE_EQ(*m.assumption3.beta, 0.01);
  EXPECT_DOUBLE_EQ(*m.assumption3.eta, 0.01);
  ASSERT_TRUE(m.lmi.epsilon1 && m.lmi.epsilon2 && m.lmi.nu);
  EXPECT_DOUBLE_EQ(*m.lmi.epsilon1, 1.0);
  EXPECT_DOUBLE_EQ(*m.lmi.epsilon2, 100.0);
  EXPECT_DOUBLE_EQ(*m.lmi.nu, 0.01);
  EXPECT_DOUBLE_EQ(m.alarm.threshold, 0.3);
  EXPECT_DOUBLE_EQ(m.alarm.clear_threshold, 0.15);
  EXPECT_EQ(m.alarm.on_steps, 5);
  EXPECT_EQ(m.alarm.off_steps, 20);
  EXPECT_DOUBLE_EQ(m.envelope.max_state_error, 10.0);  // default
  EXPECT_EQ(m.source, kSource / "models/car_like_paper.toml");
  EXPECT_EQ(m.source_sha256, spoofguard::common::sha256_file_hex(kSource / "models/car_like_paper.toml"));
  EXPECT_EQ(m.source_sha256.size(), 64u);
}

TEST(ModelFile, HeadingModelHasAutoConstantsAndSearchedMultipliers) {
  const sm::Model m = sm::load_model(kSource / "models/car_like_heading.toml");
  EXPECT_EQ(m.name, "car_like_heading");
  EXPECT_EQ(m.n(), 3);
  EXPECT_EQ(m.m(), 3);
  EXPECT_EQ(m.q(), 2);
  EXPECT_EQ(m.C, Eigen::Matrix3d::Identity());
  Eigen::MatrixXd Phi(3, 2);
  Phi << 1, 0, 0, 1, 0, 0;
  EXPECT_EQ(m.Phi, Phi);
  EXPECT_EQ(m.A, Eigen::Matrix3d::Identity());  // default for car_like without [linear]
  // "heading measured and trusted; constants auto; multipliers searched" (docs/math.md 7.3).
  EXPECT_FALSE(m.assumption3.rho.has_value());
  EXPECT_FALSE(m.assumption3.beta.has_value());
  EXPECT_FALSE(m.assumption3.eta.has_value());
  EXPECT_FALSE(m.lmi.epsilon1.has_value());
  EXPECT_FALSE(m.lmi.epsilon2.has_value());
  EXPECT_FALSE(m.lmi.nu.has_value());
}

TEST(ModelFile, AutoConstantsAndDefaultsOnCarLike) {
  const std::string text = R"(
[model]
name = "m"
kind = "car_like"
dt = 0.1
[vehicle]
wheelbase = 2
v_max = 1
delta_max = 0.5
k_d = 1
k_psi = 1
[sensors]
C = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
Phi = [[1], [0], [0]]
A_f = [[2, 1, 0], [-1, 2, 0], [0, 0, 3]]
[assumption3]
rho = "auto"
beta = "auto"
eta = 0
[lmi]
epsilon1 = 0
epsilon2 = "search"
nu = 1e-3
[envelope]
max_state_error = 2.5
)";
  const sm::Model m = sm::parse_model(text, "inline.toml");
  EXPECT_FALSE(m.assumption3.rho.has_value());
  EXPECT_FALSE(m.assumption3.beta.has_value());
  EXPECT_DOUBLE_EQ(*m.assumption3.eta, 0.0);
  EXPECT_DOUBLE_EQ(*m.lmi.epsilon1, 0.0);
  EXPECT_DOUBLE_EQ(m.envelope.max_state_error, 2.5);
  EXPECT_EQ(m.alarm.on_steps, 5);  // defaults of model.hpp
  EXPECT_EQ(m.alarm.off_steps, 20);
  EXPECT_TRUE(m.source.empty());
  EXPECT_EQ(m.source_sha256, spoofguard::common::sha256_hex(text));
}

TEST(ModelFile, GenericModel) {
  const std::string text = R"(
[model]
name = "double_integrator"
kind = "generic"
dt = 0.1
[linear]
A = [[1, 0.1], [0, 1]]
[sensors]
C = [[1, 0]]
Phi = [[1]]
A_f = [[5]]
[assumption3]
rho = 0
beta = 0
eta = 0
[lmi]
epsilon1 = "search"
epsilon2 = "search"
nu = "search"
)";
  const sm::Model m = sm::parse_model(text, "inline.toml");
  EXPECT_EQ(m.kind, sm::ModelKind::kGeneric);
  EXPECT_FALSE(m.has_vehicle);
  EXPECT_EQ(m.n(), 2);
  EXPECT_EQ(m.p(), 3);
}

TEST(ModelFile, GenericExampleLoads) {
  // models/generic_example.toml, written out in docs/model-format.md.
  const sm::Model m = sm::load_model(kSource / "models/generic_example.toml");
  EXPECT_EQ(m.name, "generic_example");
  EXPECT_EQ(m.kind, sm::ModelKind::kGeneric);
  EXPECT_FALSE(m.has_vehicle);
  EXPECT_DOUBLE_EQ(m.dt, 0.05);
  ASSERT_EQ(m.n(), 4);
  ASSERT_EQ(m.m(), 2);
  ASSERT_EQ(m.q(), 1);
  EXPECT_EQ(m.A_f, 10.0 * Eigen::Matrix2d::Identity());
  // Spectral radius of A: the rotation block [0.9 0.3; -0.3 0.9] has |lambda| = sqrt(0.9^2 + 0.3^2);
  // the rest of the (block lower triangular) A contributes 0.8 and 0.5.
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(m.A, false).eigenvalues();
  EXPECT_NEAR(eig.cwiseAbs().maxCoeff(), std::sqrt(0.9), 1e-12);
  // (A, C) observable, hence detectable: the observability matrix [C; CA; CA^2; CA^3] has rank 4.
  Eigen::MatrixXd O(4 * m.m(), m.n());
  Eigen::MatrixXd CAk = m.C;
  for (int k = 0; k < 4; ++k, CAk = CAk * m.A) O.middleRows(k * m.m(), m.m()) = CAk;
  EXPECT_EQ(Eigen::FullPivLU<Eigen::MatrixXd>(O).rank(), 4);
  ASSERT_TRUE(m.assumption3.rho && m.assumption3.beta && m.assumption3.eta);  // declared: f unknown
  EXPECT_DOUBLE_EQ(*m.assumption3.rho, 0.02);
  EXPECT_DOUBLE_EQ(*m.assumption3.beta, 0.001);
  EXPECT_DOUBLE_EQ(*m.assumption3.eta, 0.0);
  EXPECT_FALSE(m.lmi.epsilon1.has_value());
  EXPECT_FALSE(m.lmi.epsilon2.has_value());
  EXPECT_FALSE(m.lmi.nu.has_value());
  EXPECT_FALSE(m.synthesis.Q.has_value());
}

TEST(ModelFile, ComplexEigenvaluesWithNegativeRealPartAreRejected) {
  // A_f = [[-1, 5], [-5, -1]]: eigenvalues -1 +- 5i.
  const std::string msg = parse_error(R"(
[model]
name = "m"
kind = "generic"
dt = 0.1
[linear]
A = [[1, 0], [0, 1]]
[sensors]
C = [[1, 0], [0, 1]]
Phi = [[1], [0]]
A_f = [[-1, 5], [-5, -1]]
[assumption3]
rho = 0
beta = 0
eta = 0
[lmi]
epsilon1 = 1
epsilon2 = 1
nu = 1
)");
  EXPECT_THAT(msg, HasSubstr("inline.toml: sensors.A_f: expected -A_f Hurwitz"));
  EXPECT_THAT(msg, HasSubstr("-1 "));
  EXPECT_THAT(msg, HasSubstr("5i"));
}

TEST(ModelFile, UnreadableFileNamesTheFile) {
  const std::string msg = load_error(kSource / "tests/models/bad_models/does_not_exist.toml");
  EXPECT_THAT(msg, HasSubstr("does_not_exist.toml: file: expected a readable file"));
  const std::string dir = load_error(kSource / "tests/models/bad_models");
  EXPECT_THAT(dir, HasSubstr("expected a readable file, got a directory"));
}

TEST(ModelFile, MessagesAreOneLine) {
  const std::string msg = load_error(kSource / "tests/models/bad_models/syntax_error.toml");
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(Sha256, KnownVectors) {
  // FIPS 180-2 test vectors.
  EXPECT_EQ(spoofguard::common::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(spoofguard::common::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_THROW(spoofguard::common::sha256_file_hex(kSource / "no/such/file"), spoofguard::common::InputError);
}

// ---- bad model files: one problem each, in tests/models/bad_models/ --------------------------

struct BadModelCase {
  const char* file;
  const char* key;       // the key the message must name
  const char* expected;  // another piece of the message
};

class BadModelFile : public ::testing::TestWithParam<BadModelCase> {};

TEST_P(BadModelFile, IsRejectedWithFileAndKey) {
  const BadModelCase& c = GetParam();
  const std::filesystem::path file = kSource / "tests/models/bad_models" / c.file;
  ASSERT_TRUE(std::filesystem::exists(file)) << file;
  const std::string msg = load_error(file);
  EXPECT_THAT(msg, HasSubstr(file.string() + ": ")) << msg;
  EXPECT_THAT(msg, HasSubstr(std::string(": ") + c.key)) << msg;
  EXPECT_THAT(msg, HasSubstr(c.expected)) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  try {
    sm::load_model(file);
  } catch (const spoofguard::common::InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_THAT(e.key(), HasSubstr(c.key));
  } catch (...) {
  }
}

INSTANTIATE_TEST_SUITE_P(
    ModelFile, BadModelFile,
    ::testing::Values(
        BadModelCase{"unknown_key.toml", "vehicle.mass", "unknown key"},
        BadModelCase{"unknown_table.toml", "controller", "unknown table"},
        BadModelCase{"missing_key.toml", "model.dt", "missing key"},
        BadModelCase{"missing_table.toml", "sensors", "missing table"},
        BadModelCase{"wrong_type.toml", "vehicle.v_max", "expected a number, got a string \"fast\""},
        BadModelCase{"wrong_type_integer.toml", "alarm.on_steps", "expected an integer, got a float"},
        BadModelCase{"ragged_matrix.toml", "sensors.C", "rows of equal length, got row 2 with 2 entries"},
        BadModelCase{"shape_C_vs_A.toml", "sensors.C", "expected 3 columns"},
        BadModelCase{"shape_Phi_vs_C.toml", "sensors.Phi", "expected 2 rows"},
        BadModelCase{"shape_A_f.toml", "sensors.A_f", "expected 2 x 2"},
        BadModelCase{"nan_value.toml", "vehicle.k_d", "expected a finite number, got nan"},
        BadModelCase{"inf_value.toml", "vehicle.wheelbase", "expected a finite number, got inf"},
        BadModelCase{"nan_in_matrix.toml", "sensors.A_f[0][0]", "expected a finite number, got nan"},
        BadModelCase{"dt_negative.toml", "model.dt", "expected a number > 0 [s], got -0.05"},
        BadModelCase{"dt_zero.toml", "model.dt", "expected a number > 0 [s], got 0"},
        BadModelCase{"non_hurwitz_A_f.toml", "sensors.A_f",
                     "expected -A_f Hurwitz (every eigenvalue of A_f with real part > 0), got eigenvalue -1"},
        BadModelCase{"unstable_discrete_filter.toml", "sensors.A_f",
                     "expected every eigenvalue of I - dt A_f inside the unit circle"},
        BadModelCase{"bad_name.toml", "model.name", "expected a C++ identifier"},
        BadModelCase{"sample_period_not_multiple.toml", "sensors.sample_period",
                     "expected every period a positive integer multiple of model.dt = 0.05 s (at most 1e6 steps), got 0.12 for channel 2"},
        BadModelCase{"sample_period_wrong_count.toml", "sensors.sample_period",
                     "expected 2 periods [s] (one per row of sensors.C), got 1"},
        BadModelCase{"bad_kind.toml", "model.kind", "expected \"car_like\" or \"generic\", got \"bicycle\""},
        BadModelCase{"auto_on_generic.toml", "assumption3.rho", "\"auto\" needs a known f"},
        BadModelCase{"generic_missing_linear.toml", "linear", "required for kind = \"generic\""},
        BadModelCase{"car_like_A_not_identity.toml", "linear.A", "expected the 3 x 3 identity"},
        BadModelCase{"delta_max_too_large.toml", "vehicle.delta_max", "expected a number < pi/2"},
        BadModelCase{"nu_zero.toml", "lmi.nu", "expected a number > 0 or \"search\", got 0"},
        BadModelCase{"negative_epsilon.toml", "lmi.epsilon1", "expected a number >= 0 or \"search\", got -1"},
        BadModelCase{"bad_keyword.toml", "lmi.epsilon2", "or \"search\", got a string \"auto\""},
        BadModelCase{"alarm_clear_above.toml", "alarm.clear_threshold", "expected clear_threshold <= alarm.threshold"},
        BadModelCase{"syntax_error.toml", "line 11", "expected valid TOML"},
        BadModelCase{"synthesis_k_min_zero.toml", "synthesis.k_min", "expected a number > 0, got 0"},
        BadModelCase{"synthesis_k_max_below_k_min.toml", "synthesis.k_max",
                     "expected a number > synthesis.k_min = 0.5 (the normalization k_min I <= K <= k_max I), got 0.1"},
        BadModelCase{"synthesis_multiplier_min_negative.toml", "synthesis.multiplier_min",
                     "expected a number > 0, got -1"},
        BadModelCase{"synthesis_multiplier_max_below_min.toml", "synthesis.multiplier_max",
                     "expected a number > synthesis.multiplier_min = 0.5 (the box of the searched multipliers), got 0.25"},
        BadModelCase{"synthesis_attack_contraction_one.toml", "synthesis.attack_contraction",
                     "expected a number >= 0 and < 1"},
        BadModelCase{"synthesis_Q_shape.toml", "synthesis.Q", "expected 5 x 5 (p = n + m = 5), got 3 x 3"},
        BadModelCase{"synthesis_Q_not_symmetric.toml", "synthesis.Q",
                     "expected a symmetric matrix (Q[i][j] = Q[j][i] exactly), got Q[0][1] = 0.1 and Q[1][0] = 0"},
        BadModelCase{"synthesis_Q_not_positive_definite.toml", "synthesis.Q",
                     "expected a positive definite matrix"},
        BadModelCase{"synthesis_unknown_key.toml", "synthesis.margin", "unknown key"},
        BadModelCase{"synthesis_certificate_unknown.toml", "synthesis.certificate",
                     "expected \"paper\", \"realizable\" or \"both\", got \"theorem2\""},
        BadModelCase{"synthesis_leak_with_dead_reckoning.toml", "synthesis.dead_reckoning",
                     "expected no objective = \"leak\" with it (dead-reckoning gains are fixed, there is no leak to "
                     "minimize) unless certificate = \"realizable\""},
        BadModelCase{"synthesis_min_margin_realizable_one.toml", "synthesis.min_margin",
                     "expected < 1 under certificate \"realizable\" (a Theorem R margin 1 - rate), got 1"}),
    [](const ::testing::TestParamInfo<BadModelCase>& info) {
      std::string name = info.param.file;
      name = name.substr(0, name.find('.'));
      return name;
    });

TEST(ModelFile, EveryBadModelFileIsCovered) {
  // Each file in bad_models/ must be rejected (another suite reuses them for exit code 2).
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSource / "tests/models/bad_models")) {
    if (entry.path().extension() != ".toml") continue;
    ++count;
    EXPECT_THAT(load_error(entry.path()), ::testing::Not(HasSubstr("NO ERROR"))) << entry.path();
    EXPECT_THAT(load_error(entry.path()), ::testing::Not(HasSubstr("WRONG EXCEPTION"))) << entry.path();
  }
  EXPECT_GE(count, 38);
}

// ---- [synthesis] ---------------------------------------------------------------------------

namespace {

// A valid car_like model (n = 3, m = 2, p = 5) followed by `synthesis` (a [synthesis] table or "").
std::string with_synthesis(const std::string& synthesis) {
  return R"(
[model]
name = "m"
kind = "car_like"
dt = 0.05
[vehicle]
wheelbase = 3
v_max = 2
delta_max = 0.6
k_d = 2
k_psi = 2
[sensors]
C = [[1, 0, 0], [0, 1, 0]]
Phi = [[1, 0], [0, 1]]
A_f = [[10, 0], [0, 10]]
[assumption3]
rho = "auto"
beta = "auto"
eta = "auto"
[lmi]
epsilon1 = "search"
epsilon2 = "search"
nu = "search"
)" + synthesis;
}

}  // namespace

TEST(ModelFile, SynthesisDefaultsWhenTableIsAbsent) {
  const sm::Model m = sm::parse_model(with_synthesis(""), "inline.toml");
  EXPECT_EQ(m.synthesis.k_min, 1e-3);  // docs/model-format.md [synthesis]
  EXPECT_EQ(m.synthesis.k_max, 1.0);
  EXPECT_EQ(m.synthesis.multiplier_min, 1e-8);
  EXPECT_EQ(m.synthesis.multiplier_max, 1e3);
  EXPECT_EQ(m.synthesis.attack_contraction, 0.5);
  EXPECT_FALSE(m.synthesis.Q.has_value());
  // An empty table keeps every default too.
  const sm::Model empty = sm::parse_model(with_synthesis("[synthesis]\n"), "inline.toml");
  EXPECT_EQ(empty.synthesis.k_min, 1e-3);
  EXPECT_EQ(empty.synthesis.k_max, 1.0);
  EXPECT_FALSE(empty.synthesis.Q.has_value());
}

TEST(ModelFile, SynthesisValuesAreRead) {
  const sm::Model m = sm::parse_model(with_synthesis(R"([synthesis]
k_min = 0.01
k_max = 100
multiplier_min = 1e-6
multiplier_max = 50
attack_contraction = 0
)"),
                                      "inline.toml");
  EXPECT_EQ(m.synthesis.k_min, 0.01);
  EXPECT_EQ(m.synthesis.k_max, 100.0);  // TOML integer accepted as a number
  EXPECT_EQ(m.synthesis.multiplier_min, 1e-6);
  EXPECT_EQ(m.synthesis.multiplier_max, 50.0);
  EXPECT_EQ(m.synthesis.attack_contraction, 0.0);  // boundary: 0 is allowed
  EXPECT_FALSE(m.synthesis.Q.has_value());
  // One bound alone: the other keeps its default.
  const sm::Model lower = sm::parse_model(with_synthesis("[synthesis]\nk_min = 0.5\n"), "inline.toml");
  EXPECT_EQ(lower.synthesis.k_min, 0.5);
  EXPECT_EQ(lower.synthesis.k_max, 1.0);
}

TEST(ModelFile, SynthesisQIsRead) {
  const sm::Model m = sm::parse_model(with_synthesis(R"([synthesis]
Q = [[2, 0.5, 0, 0, 0], [0.5, 2, 0, 0, 0], [0, 0, 1, 0, 0], [0, 0, 0, 0.1, 0], [0, 0, 0, 0, 0.1]]
)"),
                                      "inline.toml");
  ASSERT_TRUE(m.synthesis.Q.has_value());
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(5, 5);
  Q(0, 0) = Q(1, 1) = 2;
  Q(0, 1) = Q(1, 0) = 0.5;
  Q(2, 2) = 1;
  Q(3, 3) = Q(4, 4) = 0.1;
  EXPECT_EQ(*m.synthesis.Q, Q);
  EXPECT_EQ(m.synthesis.k_min, 1e-3);  // the other keys keep their defaults
}

TEST(ModelFile, SynthesisBoundaryAndNonFiniteValuesAreRejected) {
  const std::string rows4 = "[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 0, 1, 0, 0], [0, 0, 0, 1, 0], ";
  struct Case {
    std::string table;     // the body of [synthesis]
    std::string expected;  // a piece of the message
  };
  const Case cases[] = {
      // A lower bound alone above the default upper bound names the key that was written.
      {"k_min = 2", "inline.toml: synthesis.k_min: expected a number < synthesis.k_max = 1 (default; "},
      {"multiplier_max = 1e-9",
       "inline.toml: synthesis.multiplier_max: expected a number > synthesis.multiplier_min = 1e-08"},
      {"k_min = 1\nk_max = 1", "synthesis.k_max: expected a number > synthesis.k_min = 1"},  // empty interior
      {"k_max = -1", "synthesis.k_max: expected a number > 0, got -1"},
      {"attack_contraction = -0.1", "synthesis.attack_contraction: expected a number >= 0 and < 1"},
      {"k_max = inf", "synthesis.k_max: expected a finite number, got inf"},
      {"attack_contraction = nan", "synthesis.attack_contraction: expected a finite number, got nan"},
      {"multiplier_min = \"search\"", "synthesis.multiplier_min: expected a number, got a string \"search\""},
      // Q: a non-finite entry, singular (semidefinite), one asymmetric bit, a wrong shape.
      {"Q = [" + rows4 + "[0, 0, 0, 0, nan]]", "synthesis.Q[4][4]: expected a finite number, got nan"},
      {"Q = [" + rows4 + "[0, 0, 0, 0, 0]]", "synthesis.Q: expected a positive definite matrix"},
      {"Q = [[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 0, 1, 0, 0], [0, 0, 0, 1, 0.30000000000000004], [0, 0, 0, 0.3, 1]]",
       "synthesis.Q: expected a symmetric matrix (Q[i][j] = Q[j][i] exactly), got Q[3][4] = 0.30000000000000004 and "
       "Q[4][3] = 0.3"},
      {"Q = [[1, 0, 0, 0, 0]]", "synthesis.Q: expected 5 x 5 (p = n + m = 5), got 1 x 5"},
  };
  for (const Case& c : cases) {
    EXPECT_THAT(parse_error(with_synthesis("[synthesis]\n" + c.table + "\n")), HasSubstr(c.expected)) << c.table;
  }
}

// Messages quote a number with the fewest significant digits that read back to it ("%.<d>g"),
// 17 for subnormal values. Independent route: printf's %.*g at increasing digits until strtod
// reads it back without ERANGE; and hand-written texts for the cases that show the rule.
namespace {

std::string shortest_by_printf(double x) {
  char text[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, x);
    errno = 0;
    const double back = std::strtod(text, nullptr);
    if (errno == ERANGE) break;
    if (back == x) return text;
  }
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}

std::string generic_with_dt(const std::string& dt) {
  return "[model]\nname = \"g\"\nkind = \"generic\"\ndt = " + dt +
         "\n[linear]\nA = [[1]]\n[sensors]\nC = [[1]]\nPhi = [[1]]\nA_f = [[5]]\n"
         "[assumption3]\nrho = 0\nbeta = 0\neta = 0\n[lmi]\nepsilon1 = 0\nepsilon2 = 0\nnu = 1\n";
}

}  // namespace

TEST(ModelFile, MessagesQuoteTheShortestNumberThatReadsBack) {
  const std::pair<std::string, std::string> by_hand[] = {
      {"-0.1", "-0.1"},
      {"-0.333333333333333314829616256247", "-0.3333333333333333"},  // 1/3 reads back from 16 digits
      {"-0.30000000000000004", "-0.30000000000000004"},              // 0.1 + 0.2 needs all 17
      {"-100", "-1e+02"},                                               // one digit reads back
      {"-123.5", "-123.5"},
      {"-0.0", "-0"},
      {"-5e-324", "-4.9406564584124654e-324"},  // subnormal: 17 digits
      {"-2.2250738585072014e-308", "-2.2250738585072014e-308"},  // smallest normal
  };
  for (const auto& [dt, text] : by_hand) {
    EXPECT_THAT(parse_error(generic_with_dt(dt)), EndsWith("model.dt: expected a number > 0 [s], got " + text)) << dt;
  }
  for (const double dt : {-0.1, -1.0 / 3, -100.0, -1e-300, -123456789.125, -2.5e-310, -1.7976931348623157e308,
                          -0.30000000000000004, -1e23}) {
    char literal[40];
    std::snprintf(literal, sizeof literal, "%.17g", dt);
    EXPECT_THAT(parse_error(generic_with_dt(literal)),
                EndsWith("model.dt: expected a number > 0 [s], got " + shortest_by_printf(dt)))
        << literal;
  }
}

TEST(ModelFile, TopLevelKeyOutsideATableIsRejected) {
  EXPECT_THAT(parse_error("answer = 42\n"), HasSubstr("inline.toml: answer: expected one of the tables"));
}
