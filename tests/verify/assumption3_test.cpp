// Assumption 3: the search of (13), (14), (30) against the analytic constants of docs/math.md D19-D21,
// and the check of declared constants with witnesses that are evaluated here independently (the
// car-like Delta f of (D16) written out in this file, not the library's f).
#include "spoofguard/common/error.hpp"
#include "spoofguard/verify/assumption3.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>

#include "generic_model.hpp"
#include "spoofguard/models/model.hpp"

namespace {

namespace sm = spoofguard::models;
namespace sv = spoofguard::verify;
using ::testing::HasSubstr;

const std::string kPaperFile = SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml";
const std::string kHeadingFile = SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml";

std::string read_text(const std::string& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// The paper model with other [assumption3] values (and optionally other dt, v_max).
sm::Model paper_variant(const std::string& rho, const std::string& beta, const std::string& eta,
                        const std::string& dt = "0.05", const std::string& v_max = "2.0") {
  std::string text = read_text(kPaperFile);
  text = replace_once(text, "dt = 0.05 ", "dt = " + dt + " ");
  text = replace_once(text, "v_max = 2.0 ", "v_max = " + v_max + " ");
  text = replace_once(text, "\nrho = -10.0", "\nrho = " + rho);
  text = replace_once(text, "\nbeta = 0.01 ", "\nbeta = " + beta + " ");
  text = replace_once(text, "\neta = 0.01 ", "\neta = " + eta + " ");
  return sm::parse_model(text, "variant.toml");
}

/// Independent terms of (13)/(14) for the car-like model (D16): Delta f = dt v [cos phi - cos phi^,
/// sin phi - sin phi^, 0, ...], evaluated in long double.
struct Terms {
  long double cross, error2, df2;
};
Terms independent_terms(double dt, const sv::Assumption3Point& point) {
  const long double v = point.u(0);
  const long double phi = point.z(2), phi_hat = point.z_hat(2);
  Terms t{0, 0, 0};
  const long double dfx = dt * v * (std::cos(phi) - std::cos(phi_hat));
  const long double dfy = dt * v * (std::sin(phi) - std::sin(phi_hat));
  for (Eigen::Index i = 0; i < point.z.size(); ++i) {
    const long double e = static_cast<long double>(point.z(i)) - point.z_hat(i);
    t.error2 += e * e;
  }
  const long double ex = static_cast<long double>(point.z(0)) - point.z_hat(0);
  const long double ey = static_cast<long double>(point.z(1)) - point.z_hat(1);
  t.cross = ex * dfx + ey * dfy;
  t.df2 = dfx * dfx + dfy * dfy;
  return t;
}

void expect_in_envelope(const sm::Model& model, const sv::Assumption3Point& point) {
  ASSERT_EQ(point.z.size(), model.p());
  ASSERT_EQ(point.z_hat.size(), model.p());
  EXPECT_GE(point.u(0), 0.0);
  EXPECT_LE(point.u(0), model.vehicle.v_max);
  EXPECT_LE(std::abs(point.u(1)), model.vehicle.delta_max);
  for (Eigen::Index i = 0; i < point.z.size(); ++i) {
    EXPECT_LE(std::abs(point.z(i) - point.z_hat(i)), model.envelope.max_state_error) << "component " << i;
  }
  EXPECT_GT((point.z - point.z_hat).norm(), 0.0);
}

// A generic model: f unknown to spoofguard (a double integrator).
sm::Model generic_model() {
  return spoofguard::model_test::generic_model("[[1, 0.1], [0, 1]]", "[[1, 0]]", "[[1]]", "[[5]]");
}

// ---------------------------------------------------------------------------------------------
// The analytic constants against the numbers derived by hand in docs/math.md 5 (D19-D21).

TEST(Assumption3Analytic, MatchesHandDerivedNumbers) {
  const sm::Model paper = sm::load_model(kPaperFile);
  const auto at0 = sv::analytic_constants(paper, 0.0);
  ASSERT_TRUE(at0.has_value());
  EXPECT_NEAR(at0->rho, 0.05, 1e-15);        // (D19) dt v_max / 2
  EXPECT_NEAR(at0->beta, 0.01, 1e-15);       // (D20) at eta = 0: (dt v_max)^2
  EXPECT_NEAR(at0->lipschitz, 0.1, 1e-15);   // (D21) dt v_max
  const auto at001 = sv::analytic_constants(paper, 0.01);
  ASSERT_TRUE(at001.has_value());
  EXPECT_NEAR(at001->beta, 0.0100249, 5e-8);  // 0.1 (0.1 + sqrt(0.0101)) / 2
  EXPECT_NEAR(at001->rho, 0.05, 1e-15);
  // beta*(eta) is even in eta and increasing in |eta|.
  EXPECT_DOUBLE_EQ(sv::analytic_constants(paper, -0.2)->beta, sv::analytic_constants(paper, 0.2)->beta);
  EXPECT_GT(sv::analytic_constants(paper, 0.2)->beta, at001->beta);
}

TEST(Assumption3Analytic, UnknownForGenericModels) {
  const sm::Model generic = generic_model();
  EXPECT_FALSE(sv::analytic_constants(generic, 0.0).has_value());
}

// ---------------------------------------------------------------------------------------------
// The ratios at one point.

TEST(Assumption3Ratios, PureHeadingErrorHasZeroOneSidedRatio) {
  // docs/math.md 5.2: phi = 1, phi^ = 0, equal positions and w.
  const sm::Model paper = sm::load_model(kPaperFile);
  sv::Assumption3Point point;
  point.z = Eigen::VectorXd::Zero(5);
  point.z_hat = Eigen::VectorXd::Zero(5);
  point.z(2) = 1.0;
  point.u << 2.0, 0.1;
  const sv::Assumption3Ratios r = sv::assumption3_ratios(paper, point, 0.01);
  EXPECT_DOUBLE_EQ(r.one_sided, 0.0);
  const double chi2 = std::pow(std::cos(1.0) - 1.0, 2) + std::pow(std::sin(1.0), 2);  // = (2 sin 1/2)^2
  EXPECT_NEAR(r.inner, 0.01 * chi2, 1e-15);
  EXPECT_NEAR(r.lipschitz, 0.1 * std::sqrt(chi2), 1e-15);
}

TEST(Assumption3Ratios, RejectsEqualPointsAndGenericModels) {
  const sm::Model paper = sm::load_model(kPaperFile);
  sv::Assumption3Point point;
  point.z = Eigen::VectorXd::Ones(5);
  point.z_hat = Eigen::VectorXd::Ones(5);
  point.u << 1.0, 0.0;
  EXPECT_THROW(sv::assumption3_ratios(paper, point, 0.0), spoofguard::common::InternalError);
  point.z_hat = Eigen::VectorXd::Zero(4);
  EXPECT_THROW(sv::assumption3_ratios(paper, point, 0.0), spoofguard::common::InternalError);
  const sm::Model generic = generic_model();
  sv::Assumption3Point g;
  g.z = Eigen::VectorXd::Ones(3);
  g.z_hat = Eigen::VectorXd::Zero(3);
  g.u << 0.0, 0.0;
  EXPECT_THROW(sv::assumption3_ratios(generic, g, 0.0), spoofguard::common::InternalError);
  EXPECT_THROW(sv::search_assumption3(generic, 0.0), spoofguard::common::InternalError);
}

TEST(Assumption3Search, RejectsNonFiniteEta) {
  const sm::Model paper = sm::load_model(kPaperFile);
  EXPECT_THROW(sv::search_assumption3(paper, std::nan("")), spoofguard::common::NumericalError);
  EXPECT_THROW(sv::search_assumption3(paper, HUGE_VAL), spoofguard::common::NumericalError);
}

TEST(Assumption3Envelope, ReadsVehicleAndEnvelope) {
  const sm::Model paper = sm::load_model(kPaperFile);
  const sv::Assumption3Envelope e = sv::assumption3_envelope(paper);
  EXPECT_DOUBLE_EQ(e.v_max, 2.0);
  EXPECT_DOUBLE_EQ(e.delta_max, 0.6283185307179586);
  EXPECT_DOUBLE_EQ(e.max_state_error, 10.0);  // default of model.hpp
}

// ---------------------------------------------------------------------------------------------
// The search finds the analytic suprema (within 1 %) and never exceeds them (beyond rounding).

void expect_search_matches_analytic(const sm::Model& model, double eta) {
  SCOPED_TRACE("model dt = " + std::to_string(model.dt) + ", v_max = " + std::to_string(model.vehicle.v_max) +
               ", eta = " + std::to_string(eta));
  const sv::Assumption3Search search = sv::search_assumption3(model, eta);
  // Reference values: (D19)-(D21) computed here from the hand formulas, not from the library.
  const double a = model.dt * model.vehicle.v_max;
  const double rho_star = a / 2;
  const double beta_star = a * (a + std::sqrt(a * a + eta * eta)) / 2;
  const double c_star = a;
  EXPECT_DOUBLE_EQ(search.eta, eta);
  EXPECT_GE(search.one_sided.value, 0.99 * rho_star);
  EXPECT_LE(search.one_sided.value, rho_star * (1 + 1e-9));
  EXPECT_GE(search.inner.value, 0.99 * beta_star);
  EXPECT_LE(search.inner.value, beta_star * (1 + 1e-9));
  EXPECT_GE(search.lipschitz.value, 0.99 * c_star);
  EXPECT_LE(search.lipschitz.value, c_star * (1 + 1e-9));
  EXPECT_GT(search.one_sided.evaluations, 0);
  // The witnesses reproduce the reported values and lie in the envelope.
  expect_in_envelope(model, search.one_sided.witness);
  expect_in_envelope(model, search.inner.witness);
  expect_in_envelope(model, search.lipschitz.witness);
  const Terms t = independent_terms(model.dt, search.one_sided.witness);
  EXPECT_NEAR(static_cast<double>(t.cross / t.error2), search.one_sided.value, 1e-9 * rho_star);
  const Terms ti = independent_terms(model.dt, search.inner.witness);
  EXPECT_NEAR(static_cast<double>((ti.df2 - eta * ti.cross) / ti.error2), search.inner.value, 1e-9 * beta_star);
}

TEST(Assumption3Search, FindsAnalyticTightValuesOnPaperModel) {
  const sm::Model paper = sm::load_model(kPaperFile);
  for (double eta : {0.0, 0.01, 0.2}) expect_search_matches_analytic(paper, eta);
}

TEST(Assumption3Search, FindsAnalyticTightValuesOnOtherDtAndVmax) {
  const sm::Model fast = paper_variant("0.1", "0.1", "0.01", "0.1", "5.0");   // a = 0.5
  const sm::Model slow = paper_variant("0.1", "0.1", "0.01", "0.02", "1.0");  // a = 0.02
  for (double eta : {0.0, 0.01, 0.2}) {
    expect_search_matches_analytic(fast, eta);
    expect_search_matches_analytic(slow, eta);
  }
}

// ---------------------------------------------------------------------------------------------
// The check of the declared constants.

TEST(Assumption3Check, PaperRhoIsInvalidWithIndependentWitness) {
  const sm::Model paper = sm::load_model(kPaperFile);
  const sv::Assumption3Check check = sv::check_assumption3(paper);
  EXPECT_EQ(check.verdict, sv::Verdict::kFail);
  EXPECT_FALSE(check.rho_valid);
  ASSERT_TRUE(check.rho_declared.has_value());
  EXPECT_DOUBLE_EQ(*check.rho_declared, -10.0);
  EXPECT_DOUBLE_EQ(check.eta_used, 0.01);
  ASSERT_TRUE(check.rho_witness.has_value());
  expect_in_envelope(paper, *check.rho_witness);
  const Terms t = independent_terms(paper.dt, *check.rho_witness);
  const long double violation = t.cross - (-10.0L) * t.error2;  // (13) violated when > 0
  EXPECT_GT(violation, 0);
  EXPECT_GT(check.rho_violation, 0);
  EXPECT_NEAR(check.rho_violation, static_cast<double>(violation), 1e-9 * static_cast<double>(violation));
  EXPECT_THAT(check.reason, HasSubstr("rho = -10 is invalid"));
  EXPECT_THAT(check.reason, HasSubstr("witness"));
  EXPECT_NEAR(check.rho_tight, 0.05, 1e-15);
  ASSERT_TRUE(check.analytic.has_value());
  ASSERT_TRUE(check.search.has_value());
}

TEST(Assumption3Check, PaperBetaIsSlightlyInvalidForEta001) {
  const sm::Model paper = sm::load_model(kPaperFile);
  const sv::Assumption3Check check = sv::check_assumption3(paper);
  EXPECT_FALSE(check.beta_valid);
  EXPECT_NEAR(check.beta_tight, 0.0100249, 5e-8);
  ASSERT_TRUE(check.beta_witness.has_value());
  expect_in_envelope(paper, *check.beta_witness);
  const Terms t = independent_terms(paper.dt, *check.beta_witness);
  const long double violation = t.df2 - 0.01L * t.error2 - 0.01L * t.cross;  // (14) violated when > 0
  EXPECT_GT(violation, 0);
  EXPECT_GT(check.beta_violation, 0);
  EXPECT_THAT(check.reason, HasSubstr("beta = 0.01 is invalid for eta = 0.01"));
  // With eta = 0 the paper's beta = 0.01 is exactly the tight value: valid (only rho fails).
  const sv::Assumption3Check eta0 = sv::check_assumption3(paper_variant("0.05", "0.01", "0"));
  EXPECT_EQ(eta0.verdict, sv::Verdict::kPass) << eta0.reason;
  EXPECT_TRUE(eta0.beta_valid);
  EXPECT_TRUE(eta0.rho_valid);
}

TEST(Assumption3Check, HeadingModelIsValid) {
  // The heading model's constants are all "auto" and its multipliers searched: eta = 0, and the tight
  // values are those of D19-D21 at eta = 0 with a = dt v_max = 0.1.
  const sm::Model heading = sm::load_model(kHeadingFile);
  const sv::Assumption3Check check = sv::check_assumption3(heading);
  EXPECT_EQ(check.verdict, sv::Verdict::kPass) << check.reason;
  EXPECT_FALSE(check.rho_declared.has_value());
  EXPECT_FALSE(check.beta_declared.has_value());
  EXPECT_FALSE(check.eta_declared.has_value());
  EXPECT_DOUBLE_EQ(check.eta_used, 0.0);
  EXPECT_TRUE(check.rho_valid);
  EXPECT_TRUE(check.beta_valid);
  EXPECT_FALSE(check.rho_witness.has_value());
  EXPECT_FALSE(check.beta_witness.has_value());
  EXPECT_DOUBLE_EQ(check.rho_violation, 0.0);
  EXPECT_DOUBLE_EQ(check.beta_violation, 0.0);
  const double a = heading.dt * heading.vehicle.v_max;
  EXPECT_NEAR(check.rho_tight, a / 2, 1e-15);    // (D19) 0.05
  EXPECT_NEAR(check.beta_tight, a * a, 1e-15);   // (D20) at eta = 0: 0.01
  EXPECT_NEAR(check.lipschitz_c, a, 1e-9);       // (D21) 0.1
  EXPECT_THAT(check.reason, HasSubstr("holds"));
  EXPECT_THAT(check.reason, HasSubstr("rho auto"));
  EXPECT_THAT(check.reason, HasSubstr("eta = 0 (auto)"));
}

TEST(Assumption3Check, BrokenConstantsReportedWithWitness) {
  const sm::Model broken = paper_variant("0.049", "0.0099", "0");
  const sv::Assumption3Check check = sv::check_assumption3(broken);
  EXPECT_EQ(check.verdict, sv::Verdict::kFail);
  EXPECT_FALSE(check.rho_valid);
  EXPECT_FALSE(check.beta_valid);
  ASSERT_TRUE(check.rho_witness.has_value());
  ASSERT_TRUE(check.beta_witness.has_value());
  expect_in_envelope(broken, *check.rho_witness);
  expect_in_envelope(broken, *check.beta_witness);
  const Terms tr = independent_terms(broken.dt, *check.rho_witness);
  EXPECT_GT(tr.cross - 0.049L * tr.error2, 0);
  const Terms tb = independent_terms(broken.dt, *check.beta_witness);
  EXPECT_GT(tb.df2 - 0.0099L * tb.error2, 0);
  EXPECT_GT(check.rho_violation, 0);
  EXPECT_GT(check.beta_violation, 0);
  EXPECT_THAT(check.reason, HasSubstr("rho = 0.049 is invalid"));
  EXPECT_THAT(check.reason, HasSubstr("beta = 0.0099 is invalid"));
}

TEST(Assumption3Check, BrokenBetaWithLargeEtaReportedWithWitness) {
  // beta*(0.2) = 0.1 (0.1 + sqrt(0.05)) / 2 = 0.016180; 0.016 is invalid, rho = 0.05 is valid.
  const sm::Model broken = paper_variant("0.05", "0.016", "0.2");
  const sv::Assumption3Check check = sv::check_assumption3(broken);
  EXPECT_EQ(check.verdict, sv::Verdict::kFail);
  EXPECT_TRUE(check.rho_valid);
  EXPECT_FALSE(check.beta_valid);
  ASSERT_TRUE(check.beta_witness.has_value());
  expect_in_envelope(broken, *check.beta_witness);
  const Terms t = independent_terms(broken.dt, *check.beta_witness);
  EXPECT_GT(t.df2 - 0.016L * t.error2 - 0.2L * t.cross, 0);
}

TEST(Assumption3Check, TightValuesExactlyAreValid) {
  // rho = rho* = 0.05 exactly and beta = beta*(0) = 0.01 exactly: proven suprema, so valid.
  const sv::Assumption3Check check = sv::check_assumption3(paper_variant("0.05", "0.01", "0.0"));
  EXPECT_EQ(check.verdict, sv::Verdict::kPass) << check.reason;
  // Just below the supremum: invalid (with a witness if double precision shows one, otherwise said so).
  const sv::Assumption3Check below = sv::check_assumption3(paper_variant("0.0499999", "0.01", "0.0"));
  EXPECT_EQ(below.verdict, sv::Verdict::kFail);
  EXPECT_FALSE(below.rho_valid);
  ASSERT_TRUE(below.rho_witness.has_value()) << below.reason;
  const Terms t = independent_terms(0.05, *below.rho_witness);
  EXPECT_GT(t.cross - 0.0499999L * t.error2, 0);
}

TEST(Assumption3Check, BelowSupremumByRoundingIsInvalidAndSaysWhetherAWitnessExists) {
  // rho = rho* (1 - 1e-11): invalid (rho* is the supremum), but the violation is of the order of the
  // rounding of Delta f at the error sizes where it exists. Either a witness that the library's own
  // evaluation shows, or the reason says that none is given; never a pass.
  const sv::Assumption3Check check = sv::check_assumption3(paper_variant("0.0499999999995", "0.01", "0.0"));
  EXPECT_EQ(check.verdict, sv::Verdict::kFail);
  EXPECT_FALSE(check.rho_valid);
  EXPECT_TRUE(check.beta_valid);
  if (check.rho_witness) {
    EXPECT_GT(check.rho_violation, 0.0);
    expect_in_envelope(sm::load_model(kPaperFile), *check.rho_witness);
  } else {
    EXPECT_DOUBLE_EQ(check.rho_violation, 0.0);
    EXPECT_THAT(check.reason, HasSubstr("no witness"));
  }
  // Within the relative rounding tolerance 1e-12 of the supremum: valid.
  const sv::Assumption3Check within = sv::check_assumption3(paper_variant("0.04999999999999995", "0.01", "0.0"));
  EXPECT_TRUE(within.rho_valid) << within.reason;
}

TEST(Assumption3Check, AutoConstantsAreValidAndEtaAutoIsEpsilonRatio) {
  const sv::Assumption3Check check = sv::check_assumption3(paper_variant("\"auto\"", "\"auto\"", "\"auto\""));
  EXPECT_EQ(check.verdict, sv::Verdict::kPass) << check.reason;
  EXPECT_FALSE(check.rho_declared.has_value());
  EXPECT_FALSE(check.beta_declared.has_value());
  EXPECT_FALSE(check.eta_declared.has_value());
  EXPECT_DOUBLE_EQ(check.eta_used, 1.0 / 100.0);  // epsilon1 / epsilon2 of the paper
  EXPECT_NEAR(check.beta_tight, 0.0100249, 5e-8);
  EXPECT_THAT(check.reason, HasSubstr("rho auto"));
  // Without declared epsilon1, epsilon2 (the heading model, all "auto", searches them), eta auto is 0.
  const sm::Model heading = sm::load_model(kHeadingFile);
  ASSERT_FALSE(heading.assumption3.eta.has_value());
  ASSERT_FALSE(heading.lmi.epsilon1.has_value());
  const sv::Assumption3Check zero = sv::check_assumption3(heading);
  EXPECT_DOUBLE_EQ(zero.eta_used, 0.0);
  EXPECT_EQ(zero.verdict, sv::Verdict::kPass) << zero.reason;
  EXPECT_NEAR(zero.beta_tight, 0.01, 1e-15);
}

TEST(Assumption3Check, GenericModelIsNotChecked) {
  const sm::Model generic = generic_model();
  const sv::Assumption3Check check = sv::check_assumption3(generic);
  EXPECT_EQ(check.verdict, sv::Verdict::kNotChecked);
  EXPECT_THAT(check.reason, HasSubstr("declared, not checked: f of a generic model is unknown to spoofguard"));
  EXPECT_FALSE(check.search.has_value());
  EXPECT_FALSE(check.analytic.has_value());
  ASSERT_TRUE(check.rho_declared.has_value());
  EXPECT_DOUBLE_EQ(*check.rho_declared, 0.0);
}

TEST(Assumption3Check, DeterministicForSeed) {
  const sm::Model paper = sm::load_model(kPaperFile);
  sv::Assumption3SearchOptions options;
  options.seed = 7;
  const sv::Assumption3Check a = sv::check_assumption3(paper, options);
  const sv::Assumption3Check b = sv::check_assumption3(paper, options);
  ASSERT_TRUE(a.search && b.search);
  EXPECT_EQ(a.search->one_sided.value, b.search->one_sided.value);
  EXPECT_EQ(a.search->inner.value, b.search->inner.value);
  EXPECT_EQ(a.search->lipschitz.value, b.search->lipschitz.value);
  EXPECT_EQ(a.search->one_sided.evaluations, b.search->one_sided.evaluations);
  EXPECT_EQ(a.search->one_sided.witness.z, b.search->one_sided.witness.z);
  EXPECT_EQ(a.search->inner.witness.z_hat, b.search->inner.witness.z_hat);
  ASSERT_TRUE(a.rho_witness && b.rho_witness);
  EXPECT_EQ(a.rho_witness->z, b.rho_witness->z);
  EXPECT_EQ(a.rho_violation, b.rho_violation);
  EXPECT_EQ(a.beta_violation, b.beta_violation);
  EXPECT_EQ(a.reason, b.reason);
}

}  // namespace
