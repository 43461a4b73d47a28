// Tests for verify/src/verification.cpp and verification_report.cpp: the whole verification of the
// paper's gains and of hand-built heading gains, and every field of the JSON report (docs/verify.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/verify/verification.hpp"

namespace spoofguard::verify {
namespace {

using json = nlohmann::json;
using ::testing::HasSubstr;

struct Fixture {
  models::Model model;
  models::GainsRecord gains;
};

Fixture paper() {
  Fixture f{models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml"), {}};
  f.gains = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json", f.model);
  return f;
}
Fixture heading() {
  Fixture f{models::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml"), {}};
  f.gains = models::load_gains_record(SPOOFGUARD_SOURCE_DIR "/models/gains/heading_hand_gains.json", f.model);
  return f;
}

const json& check(const json& doc, const std::string& name) {
  for (const json& c : doc.at("checks")) {
    if (c.at("name") == name) return c;
  }
  throw std::runtime_error("no check " + name);
}

// The car-like Delta f written here again: dt v [cos phi - cos phi^, sin phi - sin phi^, 0, ...].
double one_sided_excess(const json& witness, double dt, double rho) {
  const auto z = witness.at("z").get<std::vector<double>>();
  const auto zh = witness.at("z_hat").get<std::vector<double>>();
  const auto u = witness.at("u").get<std::vector<double>>();
  double inner = 0, norm2 = 0;
  for (std::size_t i = 0; i < z.size(); ++i) norm2 += (z[i] - zh[i]) * (z[i] - zh[i]);
  inner += (z[0] - zh[0]) * dt * u[0] * (std::cos(z[2]) - std::cos(zh[2]));
  inner += (z[1] - zh[1]) * dt * u[0] * (std::sin(z[2]) - std::sin(zh[2]));
  return inner - rho * norm2;
}

class PaperReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Fixture f = paper();
    report_ = new VerificationReport(verify_gains(f.model, f.gains));
    doc_ = new json(json::parse(report_json(*report_)));
  }
  static void TearDownTestSuite() {
    delete report_;
    delete doc_;
  }
  static VerificationReport* report_;
  static json* doc_;
};
VerificationReport* PaperReport::report_ = nullptr;
json* PaperReport::doc_ = nullptr;

TEST_F(PaperReport, TopLevelFields) {
  const json& d = *doc_;
  EXPECT_EQ(d.at("tool"), "spoofguard-verify");
  EXPECT_EQ(d.at("verdict"), "fail");
  EXPECT_EQ(d.at("model").at("name"), "car_like_paper");
  EXPECT_EQ(d.at("model").at("sha256").get<std::string>().size(), 64u);
  EXPECT_THAT(d.at("gains").at("file").get<std::string>(), HasSubstr("paper_gains.json"));
  EXPECT_EQ(d.at("gains").at("sha256").get<std::string>().size(), 64u);
  EXPECT_EQ(d.at("scalar"), "double");
  EXPECT_TRUE(d.at("scenarios").is_array());
  EXPECT_GT(d.at("wall_time_s").get<double>(), 0.0);
  std::vector<std::string> names;
  for (const json& c : d.at("checks")) {
    names.push_back(c.at("name"));
    const std::string v = c.at("verdict");
    EXPECT_TRUE(v == "pass" || v == "fail" || v == "inconclusive" || v == "not_checked") << v;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"structure", "lmi", "assumption3", "detectability", "alpha", "simulation",
                                             "identifiability", "realizable"}));
  EXPECT_EQ(d.at("certificate"), "paper");  // VerifyOptions' default: today's Theorem 2 verdict
}

TEST_F(PaperReport, Structure) {
  const json& c = check(*doc_, "structure");
  EXPECT_EQ(c.at("verdict"), "pass");
  EXPECT_TRUE(c.at("problems").empty());
  EXPECT_TRUE(c.at("sizes_match").get<bool>());
  EXPECT_TRUE(c.at("all_finite").get<bool>());
  EXPECT_EQ(c.at("k_asymmetry"), 0.0);
  EXPECT_EQ(c.at("k_relative_asymmetry"), 0.0);
  EXPECT_EQ(c.at("q_asymmetry"), 0.0);
  EXPECT_EQ(c.at("symmetry_tolerance"), kSymmetryTolerance);
  EXPECT_NEAR(c.at("k_min_eigenvalue").get<double>(), 10.0, 1e-12);
  EXPECT_NEAR(c.at("k_max_eigenvalue").get<double>(), 10.0, 1e-12);
  EXPECT_NEAR(c.at("q_min_eigenvalue").get<double>(), 0.1, 1e-14);
  EXPECT_NEAR(c.at("q_max_eigenvalue").get<double>(), 0.1, 1e-14);
  EXPECT_NEAR(c.at("k_condition").get<double>(), 1.0, 1e-12);
}

TEST_F(PaperReport, LmiCertifiedWithTheDeclaredConstants) {
  const json& c = check(*doc_, "lmi");
  EXPECT_EQ(c.at("verdict"), "pass");
  EXPECT_EQ(c.at("definiteness"), "certified");
  EXPECT_NEAR(c.at("lambda_max").get<double>(), -1.819, 5e-4);  // docs/math.md 6.2
  EXPECT_NEAR(c.at("margin").get<double>(), 1.819, 5e-4);
  EXPECT_NEAR(c.at("lambda_max_schur").get<double>(), -4.629, 5e-4);
  const double tau = c.at("tau").get<double>();
  EXPECT_GT(tau, 0.0);
  EXPECT_LT(tau, 1e-10);
  EXPECT_GE(tau, c.at("formation_error_bound").get<double>() + c.at("factorization_error_bound").get<double>());
  EXPECT_GE(c.at("eigenvalue_error_bound").get<double>(), 0.0);
  EXPECT_EQ(c.at("size"), 15);
  EXPECT_EQ(c.at("backend"), "dense_llt");
  EXPECT_TRUE(c.at("factorization_completed").get<bool>());
  EXPECT_EQ(c.at("nonzeros"), 0);
  EXPECT_TRUE(c.at("eigenvector").is_null());
  EXPECT_TRUE(c.at("multiplier_search").is_null());
  const json& k = c.at("constants");
  EXPECT_EQ(k.at("rho").at("value"), -10.0);
  EXPECT_EQ(k.at("rho").at("source"), "declared");
  EXPECT_EQ(k.at("beta").at("value"), 0.01);
  EXPECT_EQ(k.at("eta").at("value"), 0.01);
  EXPECT_EQ(k.at("epsilon1").at("value"), 1.0);
  EXPECT_EQ(k.at("epsilon2").at("value"), 100.0);
  EXPECT_EQ(k.at("nu").at("value"), 0.01);
  // c1 = 0.01 - 10 + 100 * 0.01 = -8.99, c2 = c3 = (0.01 * 100 - 1) / 2 = 0, c4 = -100.
  EXPECT_NEAR(c.at("coefficients").at("c1").get<double>(), -8.99, 1e-12);
  EXPECT_NEAR(c.at("coefficients").at("c2").get<double>(), 0.0, 1e-15);
  EXPECT_NEAR(c.at("coefficients").at("c3").get<double>(), 0.0, 1e-15);
  EXPECT_EQ(c.at("coefficients").at("c4"), -100.0);
}

TEST_F(PaperReport, LmiWithTheTightConstantsIsViolated) {
  // docs/math.md 6.2 and 7.1: with valid constants no multipliers make (27) negative definite.
  const json& t = check(*doc_, "lmi").at("with_tight_constants");
  ASSERT_FALSE(t.is_null());
  EXPECT_EQ(t.at("verdict"), "fail");
  EXPECT_EQ(t.at("definiteness"), "violated");
  EXPECT_GT(t.at("lambda_max").get<double>(), t.at("tau").get<double>());
  EXPECT_NEAR(t.at("constants").at("rho").at("value").get<double>(), 0.05, 1e-12);
  EXPECT_EQ(t.at("constants").at("rho").at("source"), "auto");
  EXPECT_EQ(t.at("constants").at("epsilon2").at("source"), "searched");
  EXPECT_FALSE(t.contains("name"));
  // The witness of the violation: v^T M v > 0, with M assembled from the constants in the report.
  const auto v = t.at("eigenvector").get<std::vector<double>>();
  ASSERT_EQ(v.size(), 15u);
  const Fixture f = paper();
  LmiConstants k;
  k.rho = t.at("constants").at("rho").at("value");
  k.beta = t.at("constants").at("beta").at("value");
  k.eta = t.at("constants").at("eta").at("value");
  k.epsilon1 = t.at("constants").at("epsilon1").at("value");
  k.epsilon2 = t.at("constants").at("epsilon2").at("value");
  k.nu = t.at("constants").at("nu").at("value");
  const Eigen::MatrixXd M = assemble_lmi27(models::augment(f.model), f.gains.K, f.gains.L, k);
  const Eigen::VectorXd ev = Eigen::Map<const Eigen::VectorXd>(v.data(), 15);
  EXPECT_GT(ev.dot(M * ev), 0.0);
}

TEST_F(PaperReport, Assumption3InvalidWithAWitness) {
  const json& c = check(*doc_, "assumption3");
  EXPECT_EQ(c.at("verdict"), "fail");
  EXPECT_THAT(c.at("reason").get<std::string>(), HasSubstr("rho"));
  EXPECT_EQ(c.at("rho_declared"), -10.0);
  EXPECT_EQ(c.at("beta_declared"), 0.01);
  EXPECT_EQ(c.at("eta_declared"), 0.01);
  EXPECT_EQ(c.at("eta_used"), 0.01);
  // docs/math.md D19, D20, D21: 0.05, 0.1 (0.1 + sqrt(0.0101)) / 2, 0.1.
  EXPECT_NEAR(c.at("rho_tight").get<double>(), 0.05, 0.0005);
  EXPECT_NEAR(c.at("beta_tight").get<double>(), 0.1 * (0.1 + std::sqrt(0.0101)) / 2.0, 1e-4);
  EXPECT_NEAR(c.at("lipschitz_c").get<double>(), 0.1, 0.001);
  EXPECT_NEAR(c.at("analytic").at("rho").get<double>(), 0.05, 1e-15);
  EXPECT_NEAR(c.at("analytic").at("lipschitz_c").get<double>(), 0.1, 1e-15);
  for (const char* s : {"one_sided", "inner", "lipschitz"}) {
    const json& w = c.at("search").at(s);
    EXPECT_GT(w.at("evaluations").get<int>(), 0) << s;
    EXPECT_EQ(w.at("witness").at("z").size(), 5u) << s;
  }
  EXPECT_FALSE(c.at("rho_valid").get<bool>());
  EXPECT_FALSE(c.at("beta_valid").get<bool>());  // 0.01 < beta*(0.01) = 0.0100249
  const json& w = c.at("witness").at("one_sided");
  ASSERT_FALSE(w.is_null());
  const double excess = one_sided_excess(w, 0.05, -10.0);
  EXPECT_GT(excess, 0.0) << "the witness violates (13) when evaluated independently";
  EXPECT_NEAR(w.at("violation").get<double>(), excess, 1e-9 * std::max(1.0, excess));
  EXPECT_EQ(w.at("z_error").size(), 5u);
  EXPECT_FALSE(c.at("witness").at("inner").is_null());
}

TEST_F(PaperReport, DetectabilityNamesTheHeading) {
  const json& c = check(*doc_, "detectability");
  EXPECT_EQ(c.at("verdict"), "fail");
  EXPECT_GT(c.at("tolerance").get<double>(), 0.0);
  EXPECT_GT(c.at("unit_circle_tolerance").get<double>(), 0.0);
  ASSERT_EQ(c.at("undetectable_modes").size(), 1u);
  const json& m = c.at("undetectable_modes")[0];
  EXPECT_NEAR(m.at("eigenvalue").get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(m.at("eigenvalue_imag").get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(m.at("eigenvalue_abs").get<double>(), 1.0, 1e-12);
  const auto v = m.at("direction").get<std::vector<double>>();
  ASSERT_EQ(v.size(), 5u);
  EXPECT_NEAR(v[2], 1.0, 1e-12);
  EXPECT_EQ(m.at("direction_imag").size(), 5u);
  EXPECT_EQ(m.at("states")[2], "phi");
  EXPECT_LT(m.at("pbh_sigma_min").get<double>(), 1e-12);
  EXPECT_THAT(m.at("description").get<std::string>(), HasSubstr("heading error phi"));
  EXPECT_THAT(c.at("consequence").get<std::string>(), HasSubstr("c1 = -8.99 < 0"));
}

TEST_F(PaperReport, AlphaNumbers) {
  const json& c = check(*doc_, "alpha");
  EXPECT_EQ(c.at("verdict"), "fail");  // rho(G) = 1: the heading is never corrected
  // Every number of (32) recomputed here with Eigen from the model and the gains record, by other
  // routes than verify/src/alpha_check.cpp (eigenvalues of Gram matrices instead of SVDs, K^-1 by
  // Cholesky, (26) through the eigenvalues of the complex solver); c and nu are the inputs, taken
  // from the report's Assumption-3 and LMI checks.
  const Fixture f = paper();
  const models::AugmentedSystem sys = models::augment(f.model);
  const double lipschitz_c = check(*doc_, "assumption3").at("lipschitz_c").get<double>();
  const double nu = check(*doc_, "lmi").at("constants").at("nu").at("value").get<double>();
  EXPECT_EQ(nu, 0.01);  // the paper's, declared in the model
  using Eigen::SelfAdjointEigenSolver;
  const auto spectral_radius = [](const Eigen::MatrixXd& m) {
    return Eigen::ComplexEigenSolver<Eigen::MatrixXd>(m, false).eigenvalues().cwiseAbs().maxCoeff();
  };
  const auto norm2 = [](const Eigen::MatrixXd& m) {
    return std::sqrt(SelfAdjointEigenSolver<Eigen::MatrixXd>(m.transpose() * m).eigenvalues().maxCoeff());
  };
  const Eigen::VectorXd phi_gram = SelfAdjointEigenSolver<Eigen::MatrixXd>(sys.Phi_a.transpose() * sys.Phi_a).eigenvalues();
  const Eigen::VectorXd q = SelfAdjointEigenSolver<Eigen::MatrixXd>(f.gains.Q).eigenvalues();
  const Eigen::VectorXd k = SelfAdjointEigenSolver<Eigen::MatrixXd>(f.gains.K).eigenvalues();
  const Eigen::Index p = sys.Aa.rows();
  const Eigen::MatrixXd G = sys.Aa - f.gains.K.llt().solve(f.gains.L.transpose()) * sys.Ca;  // (23)
  const Eigen::MatrixXd S = sys.Phi_a * sys.Phi_a.transpose() + f.gains.Q;
  const Eigen::MatrixXd theta_map = Eigen::MatrixXd::Identity(sys.Phi_a.cols(), sys.Phi_a.cols()) -
                                    2.0 * sys.Phi_a.transpose() * S.llt().solve(sys.Phi_a);  // (26)
  const double sigma_max = std::sqrt(phi_gram.maxCoeff()), norm_G = norm2(G);
  const double mu = norm_G + lipschitz_c, mu_paper = norm2(G + lipschitz_c * Eigen::MatrixXd::Identity(p, p));
  const auto alpha = [&](double m) {  // (32)
    return std::pow(sigma_max * sigma_max + q.maxCoeff(), 2) / (4.0 * q.minCoeff()) *
           (k.maxCoeff() + k.maxCoeff() * k.maxCoeff() * m * m / nu);
  };
  const std::map<std::string, double> expected{
      {"sigma_max_phi_a", sigma_max}, {"sigma_min_phi_a", std::sqrt(phi_gram.minCoeff())},
      {"q_min", q.minCoeff()},        {"q_max", q.maxCoeff()},
      {"k_min", k.minCoeff()},        {"k_max", k.maxCoeff()},
      {"lipschitz_c", lipschitz_c},   {"nu", nu},
      {"norm_G", norm_G},             {"mu", mu},
      {"mu_paper", mu_paper},         {"rho_G", spectral_radius(G)},
      {"rho_theta", spectral_radius(theta_map)},
      {"alpha_min", alpha(mu)},       {"alpha_min_paper_mu", alpha(mu_paper)}};
  for (const auto& [key, value] : expected) {
    ASSERT_TRUE(c.at(key).is_number()) << key;
    EXPECT_NEAR(c.at(key).get<double>(), value, 1e-12 * std::max(1.0, std::abs(value))) << key;
  }
  // The closed forms of docs/math.md 8.2 for the paper's numbers.
  EXPECT_NEAR(c.at("rho_G").get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(c.at("rho_theta").get<double>(), 3.0 / 7.0, 1e-12);
  EXPECT_NEAR(c.at("sigma_max_phi_a").get<double>(), 0.5, 1e-15);
  EXPECT_NEAR(c.at("sigma_min_phi_a").get<double>(), 0.5, 1e-15);
  EXPECT_NEAR(c.at("k_max").get<double>(), 10.0, 1e-13);
  EXPECT_NEAR(c.at("q_min").get<double>(), 0.1, 1e-15);
  // The searched c is a lower estimate of the analytic c = dt v_max = 0.1 (D21), within 1 %.
  EXPECT_LE(lipschitz_c, 0.1 * (1 + 1e-12));
  EXPECT_GE(lipschitz_c, 0.099);
  // alpha_min with the analytic c: 0.30625 (10 + 100 mu^2 / 0.01), mu = ||G|| + 0.1 = 1.23382
  // (||G||^2 = (1.41 + sqrt(1.41^2 - 0.64)) / 2): 4665.1. d alpha / dc = 0.30625 * 2e4 mu = 7557,
  // so c within 0.001 of 0.1 moves alpha_min by at most 7.6 = 0.16 % of it; 0.3 % holds that.
  const double analytic_mu = std::sqrt((1.41 + std::sqrt(1.41 * 1.41 - 0.64)) / 2.0) + 0.1;
  const double analytic_alpha = 0.30625 * (10.0 + 100.0 * analytic_mu * analytic_mu / 0.01);
  EXPECT_NEAR(analytic_alpha, 4665.1, 0.1);
  EXPECT_NEAR(c.at("alpha_min").get<double>(), analytic_alpha, 0.003 * analytic_alpha);
  EXPECT_LE(c.at("alpha_min").get<double>(), analytic_alpha * (1 + 1e-12));  // c below the analytic one
  EXPECT_FALSE(c.at("g_contracts").get<bool>());
  EXPECT_TRUE(c.at("theta_contracts").get<bool>());
  EXPECT_THAT(c.at("reason").get<std::string>(), HasSubstr("rho(G)"));
}

TEST_F(PaperReport, SimulationIsEvidence) {
  const json& c = check(*doc_, "simulation");
  EXPECT_EQ(c.at("verdict"), "fail");
  EXPECT_TRUE(c.at("evidence_not_proof").get<bool>());
  EXPECT_EQ(c.at("seed"), ErrorSimulationOptions{}.seed);
  EXPECT_EQ(c.at("initial_error"), 1.0);
  ASSERT_EQ(c.at("results").size(), 2u);
  for (const json& r : c.at("results")) {
    EXPECT_EQ(r.at("trajectory"), "envelope");
    EXPECT_EQ(r.at("runs"), 100);
    EXPECT_EQ(r.at("steps"), 2000);
    for (const char* k : {"worst_final_ratio", "median_final_ratio"}) EXPECT_TRUE(r.at(k).is_number()) << k;
    EXPECT_TRUE(r.at("runs_reaching_1_percent").is_number_integer());
    EXPECT_TRUE(r.at("worst_steps_to_1_percent").is_null());
    EXPECT_FALSE(r.at("diverged").get<bool>());
  }
  EXPECT_EQ(c.at("results")[0].at("system"), "printed (25)-(26)");
  EXPECT_EQ(c.at("results")[1].at("system"), "realizable observer");
}

TEST_F(PaperReport, TableSaysWhatFailedAndWhy) {
  const std::string table = report_table(*report_);
  EXPECT_THAT(table, HasSubstr("verdict: fail"));
  EXPECT_THAT(table, HasSubstr("lmi (27)"));
  EXPECT_THAT(table, HasSubstr("certified"));
  EXPECT_THAT(table, HasSubstr("heading error phi"));
  EXPECT_THAT(table, HasSubstr("alpha_min"));
  EXPECT_THAT(table, HasSubstr("rho -10 vs rho* 0.05"));
}

// Every key of every object in the report, recursively.
void collect_keys(const json& j, std::set<std::string>& keys) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      keys.insert(it.key());
      collect_keys(it.value(), keys);
    }
  } else if (j.is_array()) {
    for (const json& e : j) collect_keys(e, keys);
  }
}

TEST_F(PaperReport, EveryFieldIsDocumented) {
  std::ifstream docs(SPOOFGUARD_SOURCE_DIR "/docs/verify.md");
  const std::string text((std::istreambuf_iterator<char>(docs)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  std::set<std::string> keys;
  collect_keys(*doc_, keys);
  EXPECT_GT(keys.size(), 80u);
  for (const std::string& key : keys) {
    EXPECT_NE(text.find("`" + key + "`"), std::string::npos) << "docs/verify.md does not document the JSON field " << key;
  }
}

TEST(VerificationReport, HandBuiltHeadingGainsPassEveryCheck) {
  const Fixture f = heading();
  const VerificationReport r = verify_gains(f.model, f.gains);
  const json d = json::parse(report_json(r));
  EXPECT_EQ(d.at("verdict"), "pass") << report_table(r);
  for (const json& c : d.at("checks")) EXPECT_EQ(c.at("verdict"), "pass") << c.dump();
  const json& lmi = check(d, "lmi");
  EXPECT_GT(lmi.at("margin").get<double>(), lmi.at("tau").get<double>());
  EXPECT_EQ(lmi.at("constants").at("epsilon1").at("source"), "searched");
  // The model's constants are "auto": (27) uses the tight values, docs/math.md D19-D20 at eta = 0
  // (eta auto is 0 when the multipliers are searched): rho* = dt v_max / 2, beta* = (dt v_max)^2.
  const double a = f.model.dt * f.model.vehicle.v_max;
  const json& constants = lmi.at("constants");
  for (const char* name : {"rho", "beta", "eta"}) EXPECT_EQ(constants.at(name).at("source"), "auto") << name;
  EXPECT_NEAR(constants.at("rho").at("value").get<double>(), a / 2, 1e-15);
  EXPECT_NEAR(constants.at("beta").at("value").get<double>(), a * a, 1e-15);
  EXPECT_EQ(constants.at("eta").at("value").get<double>(), 0.0);
  EXPECT_FALSE(lmi.at("multiplier_search").is_null());
  EXPECT_FALSE(check(d, "assumption3").contains("witness"));
  EXPECT_TRUE(check(d, "detectability").at("undetectable_modes").empty());
  EXPECT_TRUE(lmi.at("with_tight_constants").is_null()) << "constants valid: no second LMI";
}

TEST(VerificationReport, FloatGainsAreCheckedAsTheFirmwareHoldsThem) {
  Fixture f = heading();
  // Entries that float cannot hold exactly: K scaled by 1 + 1/3 * 2^-20 (K^-1 L^T keeps its value
  // only up to rounding), L by 1/3.
  f.gains.K *= 1.0 + 1.0 / 3.0 * 0x1.0p-20;
  f.gains.L /= 3.0;
  VerifyOptions options;
  options.scalar = ScalarType::kFloat;
  options.error_simulation.runs = 10;
  const VerificationReport r = verify_gains(f.model, f.gains, options);
  EXPECT_EQ(json::parse(report_json(r)).at("scalar"), "float");
  EXPECT_EQ(r.verdict, Verdict::kPass) << report_table(r);
  // What the emitter writes and a float firmware holds: the double-derived gains rounded once.
  const models::ObserverMatrices om = models::derive_observer_matrices(f.model, f.gains.K, f.gains.L, f.gains.Q);
  const Eigen::MatrixXd M_f = om.correction_gain.cast<float>().cast<double>();
  const Eigen::MatrixXd gamma_f = om.attack_gain.cast<float>().cast<double>();
  const HeldGains held = gains_as_held(f.model, f.gains, ScalarType::kFloat);
  EXPECT_EQ(held.correction_gain, M_f);
  EXPECT_EQ(held.attack_gain, gamma_f);
  EXPECT_NE(M_f, om.correction_gain) << "the test needs gains that float rounds";
  // (27) is checked for G = Aa - M_f Ca: K^-1 L_eff^T reproduces M_f to rounding.
  const Eigen::MatrixXd M_eff = held.K.llt().solve(held.L.transpose());
  EXPECT_LT((M_eff - M_f).cwiseAbs().maxCoeff(), 1e-12 * M_f.cwiseAbs().maxCoeff());
  // L_eff's rounding is bounded entrywise (Higham Lemma 3.5), checked here in long double.
  const Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> exact =
      (held.K.cast<long double>() * M_f.cast<long double>()).transpose();
  EXPECT_TRUE(((held.L.cast<long double>() - exact).cwiseAbs().array() <= held.L_error.cast<long double>().array()).all());
  // ... and the certificate's bound carries it.
  const models::AugmentedSystem sys = models::augment(f.model);
  ASSERT_TRUE(r.lmi.has_value());
  EXPECT_GT(lmi27_formation_error_bound(sys, held.K, held.L, r.lmi->constants, held.L_error),
            lmi27_formation_error_bound(sys, held.K, held.L, r.lmi->constants));
  // The certificate's formation bound covers the real error: M as verify formed it (from L_eff)
  // against the exact M(K, L_true = (K M_f)^T, constants) of (27), formed here in long double.
  using MatrixLD = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const LmiConstants& k = r.lmi->constants;
  const long double c1 = static_cast<long double>(k.nu) + static_cast<long double>(k.epsilon1) * k.rho +
                         static_cast<long double>(k.epsilon2) * k.beta;
  const long double c2 = (static_cast<long double>(k.eta) * k.epsilon2 - k.epsilon1) / 2;
  const long double c4 = -static_cast<long double>(k.epsilon2);
  const Eigen::Index p = sys.Aa.rows();
  const MatrixLD K_ld = held.K.cast<long double>(), I_ld = MatrixLD::Identity(p, p);
  const MatrixLD P_ld = K_ld * sys.Aa.cast<long double>() - exact.transpose() * sys.Ca.cast<long double>();
  const MatrixLD Z_ld = MatrixLD::Zero(p, p);
  const MatrixLD blocks[3][3] = {{-K_ld + c1 * I_ld, P_ld.transpose() + c2 * I_ld, P_ld.transpose()},
                                 {P_ld + c2 * I_ld, K_ld + c4 * I_ld, Z_ld},
                                 {P_ld, Z_ld, -K_ld}};
  MatrixLD M_exact(3 * p, 3 * p);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) M_exact.block(i * p, j * p, p, p) = blocks[i][j];
  }
  const Eigen::MatrixXd M_formed = assemble_lmi27(sys, held.K, held.L, k);
  const Eigen::MatrixXd difference = (M_formed.cast<long double>() - M_exact).cast<double>();
  const double actual_error = Eigen::JacobiSVD<Eigen::MatrixXd>(difference).singularValues()(0);
  const double bound = r.lmi->certificate.formation_error_bound;
  EXPECT_GT(actual_error, 0.0) << "the test needs an L_eff that differs from L_true";
  EXPECT_LE(actual_error, bound);
  // A rounding bound, not a vacuous one: a few hundred units of rounding of ||M||.
  EXPECT_LE(bound, 1e-13 * M_formed.norm()) << actual_error;
  // and tau is the sum of the three bounds it is documented to be.
  const NegativeDefiniteCertificate& cert = r.lmi->certificate;
  EXPECT_DOUBLE_EQ(cert.tau, bound + cert.factorization_error_bound + cert.eigenvalue_error_bound);
  // The double check certifies the double-derived correction gain the same way.
  const HeldGains as_double = gains_as_held(f.model, f.gains, ScalarType::kDouble);
  EXPECT_EQ(as_double.correction_gain, om.correction_gain);
  EXPECT_LT((as_double.L - f.gains.L).cwiseAbs().maxCoeff(), 1e-12 * f.gains.L.cwiseAbs().maxCoeff());
}

TEST(VerificationReport, RecordedMultipliersAreUsed) {
  Fixture f = heading();
  f.gains.epsilon1 = 0.3;
  f.gains.epsilon2 = 30.0;
  f.gains.nu = 0.01;
  VerifyOptions options;
  options.error_simulation.runs = 10;
  const VerificationReport r = verify_gains(f.model, f.gains, options);
  ASSERT_TRUE(r.lmi.has_value());
  EXPECT_EQ(r.lmi->sources.epsilon2, ConstantSource::kRecord);
  EXPECT_EQ(r.lmi->constants.epsilon2, 30.0);
  EXPECT_FALSE(r.lmi->multiplier_search.has_value());
}

// synth verifies each record with the Assumption-3 check it ran first (verify_gains with the check
// given). That check is used, not searched again: a copy whose tight rho is planted higher sets the
// "auto" rho of (27). One computed from other inputs is refused before any work: other model data,
// [lmi] epsilons (they choose eta "auto"), search options, a declared constant edited, a check never
// computed. One Assumption-3 search and one verification in all.
TEST(VerificationReport, AGivenAssumption3CheckIsUsedAndOnlyForTheInputsItWasComputedFrom) {
  const Fixture f = heading();
  ASSERT_FALSE(f.model.assumption3.rho.has_value()) << "the test needs rho = \"auto\"";
  VerifyOptions options;
  options.error_simulation.runs = 10;
  const Assumption3Check a3 = check_assumption3(f.model, options.assumption3);
  Assumption3Check planted = a3;
  planted.rho_tight = a3.rho_tight + 0.125;
  const VerificationReport r = verify_gains(f.model, f.gains, options, planted);
  ASSERT_TRUE(r.lmi.has_value());
  EXPECT_EQ(r.lmi->sources.rho, ConstantSource::kAuto);
  EXPECT_EQ(r.lmi->constants.rho, a3.rho_tight + 0.125);
  EXPECT_EQ(r.assumption3.rho_tight, planted.rho_tight);

  std::vector<std::pair<std::string, models::Model>> models_differing;
  const auto differing = [&](const std::string& what, auto change) {
    models::Model m = f.model;
    change(m);
    models_differing.emplace_back(what, m);
  };
  differing("v_max", [](models::Model& m) { m.vehicle.v_max *= 1.5; });
  differing("wheelbase", [](models::Model& m) { m.vehicle.wheelbase += 0.5; });
  differing("dt", [](models::Model& m) { m.dt *= 0.5; });
  differing("max_state_error", [](models::Model& m) { m.envelope.max_state_error = 2.0; });
  differing("epsilon1, epsilon2", [](models::Model& m) { m.lmi.epsilon1 = 0.5, m.lmi.epsilon2 = 10.0; });
  for (const auto& [what, model] : models_differing) {
    EXPECT_THROW(verify_gains(model, f.gains, options, a3), common::InternalError) << what;
  }
  VerifyOptions other_search = options;
  other_search.assumption3.seed += 1;
  EXPECT_THROW(verify_gains(f.model, f.gains, other_search, a3), common::InternalError) << "seed";
  Assumption3Check edited = a3;
  edited.rho_declared = 0.1;
  EXPECT_THROW(verify_gains(f.model, f.gains, options, edited), common::InternalError) << "rho_declared";
  EXPECT_THROW(verify_gains(f.model, f.gains, options, Assumption3Check{}), common::InternalError) << "default";
}

TEST(VerificationReport, BrokenStructureSkipsTheChecksThatNeedIt) {
  Fixture f = paper();
  f.gains.K(0, 0) = -1.0;
  const VerificationReport r = verify_gains(f.model, f.gains);
  const json d = json::parse(report_json(r));
  EXPECT_EQ(d.at("verdict"), "fail");
  EXPECT_EQ(check(d, "structure").at("verdict"), "fail");
  for (const char* name : {"lmi", "alpha", "simulation", "identifiability"}) {
    EXPECT_EQ(check(d, name).at("verdict"), "not_checked") << name;
    EXPECT_THAT(check(d, name).at("reason").get<std::string>(), HasSubstr("structure check failed"));
  }
}

}  // namespace
}  // namespace spoofguard::verify
