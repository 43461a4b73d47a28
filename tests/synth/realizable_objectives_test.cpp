// Tests for synth/src/realizable_objectives.cpp: the objectives under certificate "realizable"
// (docs/synth.md, "Objectives"; docs/math.md 10.8). The numbers come from routes other than the
// synthesis: the record re-read and verified again, an analytic bound on the Theorem R margin of
// positions not corrected from the attacked channels, the bound rate >= spectral radius (D30).
//
// The model: the heading model with the slow attack update of tests/support/slow_attack_update.toml,
// Q = 2.25 I, so each attack error contracts by g = 0.2 per step. Bound (docs/math.md 10.8): when the
// rows x, y of M read no attacked channel (dead-reckoned, or reading w_phi only, as in the structured
// search's space), the residual x~_i + theta~_i (with a heading component where the rows read w_phi)
// is a left eigenvector of the quotient at D = 0 with eigenvalue 1 - g = 0.8, inside the polygon every
// certificate covers: no rate below 0.8, no Theorem R margin above g = 0.2, whatever the other gains.
// A design that keeps more must correct the positions from attacked channels, and so it leaks
// (docs/math.md 9.3).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>

#include "spoofguard/common/error.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/synth/synthesis.hpp"

namespace spoofguard::synth {
namespace {

using Eigen::MatrixXd;
using ::testing::HasSubstr;

constexpr double kAttackContraction = 0.2;  // g above: 2 * 0.25 / (0.25 + 2.25)
// quotient_radius is the largest modulus of eigenvalues of 6 x 6 matrices, computed to rounding
// (~1e-15 here); a margin "at the bound" is allowed this much above it.
constexpr double kEigenvalueRounding = 1e-9;

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The heading model, the slow attack update's [synthesis] table, certificate "realizable" and `synthesis`.
models::Model model_with(const std::string& synthesis) {
  const std::string text = file_text(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml") + "\n" +
                           file_text(SPOOFGUARD_SOURCE_DIR "/tests/support/slow_attack_update.toml") +
                           "certificate = \"realizable\"\n" + synthesis;
  return models::parse_model(text, "heading_slow_attack_update.toml");
}

// verify on the record as written, run here (not synth's own verification).
verify::VerificationReport verify_record(const models::Model& model, const SynthesisReport& r) {
  const models::GainsRecord record = models::parse_gains_record(r.emitted->record_text, "record.json", model);
  verify::VerifyOptions options;
  options.certificate = verify::Certificate::kRealizable;
  return verify::verify_gains(model, record, options);
}

MatrixXd correction_gain(const models::Model& model, const SynthesisReport& r) {
  const models::GainsRecord record = models::parse_gains_record(r.emitted->record_text, "record.json", model);
  return models::derive_observer_matrices(model, record.K, record.L, record.Q).correction_gain;
}

double largest(const std::vector<double>& values) { return *std::max_element(values.begin(), values.end()); }

// Objective margin: the structured search alone stops at the bound g (its positions read w_phi only);
// the search over every entry goes past it, and the record written is the larger certified margin.
TEST(RealizableMarginObjective, WritesTheLargerCertifiedMarginBeyondTheStructuredBound) {
  const models::Model model = model_with("");
  const SynthesisReport r = synthesize(model);
  ASSERT_EQ(r.outcome, SynthesisOutcome::kCertified) << r.summary << "\n" << r.explanation;
  const verify::VerificationReport v = verify_record(model, r);
  ASSERT_EQ(v.verdict, verify::Verdict::kPass) << verify::report_table(v);
  ASSERT_TRUE(v.realizable.has_value());
  EXPECT_GT(1.0 - v.realizable->rate, kAttackContraction);
  EXPECT_GT(correction_gain(model, r).topRows(2).cwiseAbs().maxCoeff(), 0.0);
  // The record is the margin objective's design, whose certificate the report gives.
  ASSERT_TRUE(r.margin_optimal.has_value());
  EXPECT_TRUE(r.margin_optimal->certified);
  EXPECT_EQ(r.margin_optimal->certified_margin, 1.0 - v.realizable->rate);
  // (D30): no certified rate is below the quotient's spectral radius.
  EXPECT_LE(r.margin_optimal->certified_margin, r.margin_optimal->margin);
  for (const std::string* text : {&r.emitted->header_text, &r.emitted->record_text}) {
    EXPECT_THAT(*text, HasSubstr("margin (the larger certified Theorem R margin"));
  }
}

TEST(RealizableLeakObjective, KeepsAMarginDeadReckoningCannotAndLeaksLessThanTheMarginOptimum) {
  constexpr double kMinMargin = 0.3;  // above the bound g = 0.2 of dead-reckoned positions
  const models::Model model = model_with("objective = \"leak\"\nmin_margin = 0.3\n");
  SynthesisOptions options;
  options.leak_evaluations = 300;  // per COBYLA run, with restarts from three starts: near what 1500 find
  const SynthesisReport r = synthesize(model, options);
  ASSERT_EQ(r.outcome, SynthesisOutcome::kCertified) << r.summary << "\n" << r.explanation;
  const verify::VerificationReport v = verify_record(model, r);
  ASSERT_EQ(v.verdict, verify::Verdict::kPass) << verify::report_table(v);
  ASSERT_TRUE(v.realizable.has_value());
  ASSERT_TRUE(v.identifiability.has_value());
  ASSERT_TRUE(v.identifiability->simulated.has_value());
  EXPECT_GE(1.0 - v.realizable->rate, kMinMargin);
  // By the bound, only gains that correct x, y from the attacked channels can keep 0.3.
  EXPECT_GT(correction_gain(model, r).topRows(2).cwiseAbs().maxCoeff(), 0.0);
  // The margin optimum searches more margin than asked for, and leaks; the leak-optimal record (its
  // leak measured by verify's check 7, projector and runtime simulation) leaks strictly less.
  ASSERT_TRUE(r.margin_optimal.has_value());
  ASSERT_TRUE(r.leak_optimal.has_value());
  EXPECT_GT(r.margin_optimal->margin, kMinMargin);
  EXPECT_GT(r.margin_optimal->max_leak, 0.0);
  const double leak = largest(v.identifiability->projector.leak);
  EXPECT_GT(leak, 0.0);
  EXPECT_LT(leak, r.margin_optimal->max_leak);
  EXPECT_LT(largest(v.identifiability->simulated->leak), r.margin_optimal->max_leak);
  // Header and record say the objective and the certified margin, and which theorem certifies them.
  for (const std::string* text : {&r.emitted->header_text, &r.emitted->record_text}) {
    EXPECT_THAT(*text, HasSubstr("Theorem R (docs/math.md 10) for the realizable (22); not Theorem 2"));
    EXPECT_THAT(*text, HasSubstr("leak (the smallest largest leak"));
    EXPECT_THAT(*text, HasSubstr("min_margin = 0.3); certified Theorem R margin 1 - rate = "));
  }
}

TEST(RealizableLeakObjective, AMinMarginAboveWhatDeadReckonedPositionsAllowIsRefusedAndWritesNothing) {
  const models::Model model = model_with("objective = \"leak\"\nmin_margin = 0.3\ndead_reckoning = [\"x\", \"y\"]\n");
  const SynthesisReport r = synthesize(model);
  EXPECT_EQ(r.outcome, SynthesisOutcome::kInfeasible) << r.summary;
  EXPECT_FALSE(writes_output(r.outcome));
  EXPECT_THAT(r.summary, HasSubstr("min_margin = 0.3"));
  // The search's best margin cannot exceed the analytic bound g (no quotient radius below 1 - g).
  ASSERT_TRUE(r.margin_optimal.has_value());
  EXPECT_LE(r.margin_optimal->margin, kAttackContraction + kEigenvalueRounding);
}

// Without min_margin: half the margin objective's certified margin (the paper route's rule, with
// Theorem R's margin). With the positions dead-reckoned the leak-free design meets any margin the
// structure allows, so the record leaks nothing (rows x, y of M zero: docs/math.md 9.3).
TEST(RealizableLeakObjective, DefaultMinMarginIsHalfTheMarginOptimumsCertifiedMargin) {
  const models::Model model = model_with("objective = \"leak\"\ndead_reckoning = [\"x\", \"y\"]\n");
  SynthesisOptions options;
  options.leak_evaluations = 300;
  const SynthesisReport r = synthesize(model, options);
  ASSERT_EQ(r.outcome, SynthesisOutcome::kCertified) << r.summary << "\n" << r.explanation;
  ASSERT_TRUE(r.margin_optimal.has_value());
  ASSERT_TRUE(r.margin_optimal->certified);
  EXPECT_EQ(r.min_margin, r.margin_optimal->certified_margin / 2);
  EXPECT_LE(r.margin_optimal->certified_margin, kAttackContraction);
  const verify::VerificationReport v = verify_record(model, r);
  ASSERT_EQ(v.verdict, verify::Verdict::kPass) << verify::report_table(v);
  ASSERT_TRUE(v.realizable.has_value());
  ASSERT_TRUE(v.identifiability.has_value());
  EXPECT_GE(1.0 - v.realizable->rate, r.min_margin);
  EXPECT_EQ(correction_gain(model, r).topRows(2).cwiseAbs().maxCoeff(), 0.0);
  for (double l : v.identifiability->projector.leak) EXPECT_LT(l, 1e-9);
}

// min_margin is a Theorem R margin 1 - rate under "realizable", in [0, 1): 1 or more is bad input,
// from the model file (its reader) and when --certificate realizable overrides the file's "both".
TEST(RealizableLeakObjective, AMinMarginOfOneOrMoreIsBadInputUnderRealizable) {
  EXPECT_THROW(model_with("objective = \"leak\"\nmin_margin = 1.5\n"), common::InputError);
  try {
    model_with("objective = \"leak\"\nmin_margin = 1\n");
    FAIL() << "accepted";
  } catch (const common::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("synthesis.min_margin: expected < 1 under certificate \"realizable\""));
  }
  const std::string heading = file_text(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const models::Model both =
      models::parse_model(heading + "\n[synthesis]\nobjective = \"leak\"\nmin_margin = 1.5\n", "heading_both.toml");
  SynthesisOptions options;
  EXPECT_NO_THROW(options.validate(both));  // a (27) margin relative to k_max: any positive number
  options.certificate = models::SynthesisCertificate::kRealizable;
  try {
    options.validate(both);
    FAIL() << "accepted";
  } catch (const common::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("car_like_heading: synthesis.min_margin: expected < 1 under certificate "
                                    "\"realizable\""));
  }
}

}  // namespace
}  // namespace spoofguard::synth
