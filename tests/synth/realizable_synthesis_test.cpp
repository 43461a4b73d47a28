// Tests for synth/src/realizable_synthesis.cpp (certificate "realizable", docs/synth.md
// "Certificates"): the heading model with the position dead-reckoned, checked by routes other than
// the synthesis itself: the record re-read and re-verified, the structure of M.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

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

std::string heading_text() {
  std::ifstream in(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The heading model with [synthesis] certificate and dead_reckoning appended (it has no [synthesis]).
models::Model heading_with(const std::string& synthesis) {
  return models::parse_model(heading_text() + "\n[synthesis]\n" + synthesis, "car_like_heading_realizable.toml");
}

TEST(RealizableSynthesis, HeadingModelWithThePositionDeadReckonedIsCertifiedByTheoremR) {
  const models::Model model = heading_with("certificate = \"realizable\"\ndead_reckoning = [\"x\", \"y\"]\n");
  const SynthesisReport r = synthesize(model);
  ASSERT_EQ(r.outcome, SynthesisOutcome::kCertified) << r.summary << "\n" << r.explanation;
  ASSERT_TRUE(r.emitted.has_value());
  EXPECT_THAT(r.emitted->header_text, HasSubstr("Theorem R"));
  EXPECT_THAT(r.emitted->record_text, HasSubstr("Theorem R"));
  // The compile-time claims: Theorem R holds, Theorem 2 does not (the position is dead-reckoned).
  EXPECT_THAT(r.emitted->header_text, HasSubstr("\ninline constexpr bool kCertifiedByTheoremR = true;\n"));
  EXPECT_THAT(r.emitted->header_text, HasSubstr("\ninline constexpr bool kCertifiedByTheorem2 = false;\n"));
  // The record as written, read back and verified again with Theorem R as its certificate.
  const models::GainsRecord record = models::parse_gains_record(r.emitted->record_text, "record.json", model);
  verify::VerifyOptions options;
  options.certificate = verify::Certificate::kRealizable;
  const verify::VerificationReport v = verify::verify_gains(model, record, options);
  EXPECT_EQ(v.verdict, verify::Verdict::kPass) << verify::report_table(v);
  ASSERT_TRUE(v.realizable.has_value());
  EXPECT_LT(v.realizable->rate, 1.0);
  // Position dead-reckoned: rows x, y of M = K^-1 L^T are zero; the heading is corrected.
  const models::ObserverMatrices om = models::derive_observer_matrices(model, record.K, record.L, record.Q);
  EXPECT_EQ(om.correction_gain.topRows(2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(std::abs(om.correction_gain(2, 2)), 0.0) << "the heading must be corrected from w_phi";
  // Objective margin: the record is the margin objective's design, the larger certified Theorem R
  // margin of the structured point and the search over every entry (whose heading row may read the
  // attacked channels and leak a little: objective "leak" keeps the structured point's zero leak,
  // tests/synth/realizable_objectives_test.cpp).
  ASSERT_TRUE(r.margin_optimal.has_value());
  EXPECT_TRUE(r.margin_optimal->certified);
  EXPECT_EQ(r.margin_optimal->certified_margin, 1.0 - v.realizable->rate);
  // (27) does not hold for them, and the report says so: Theorem 2 does not certify them.
  ASSERT_TRUE(v.lmi.has_value());
  EXPECT_NE(v.lmi->verdict, verify::Verdict::kPass);
}

TEST(RealizableSynthesis, WithEveryStateDeadReckonedNoGainsConverge) {
  // The heading uncorrected: the quotient keeps its eigenvalue 1 whatever the filter gains.
  const models::Model model = heading_with("certificate = \"realizable\"\ndead_reckoning = [\"x\", \"y\", \"phi\"]\n");
  const SynthesisReport r = synthesize(model);
  EXPECT_EQ(r.outcome, SynthesisOutcome::kCheckFailed);
  EXPECT_FALSE(r.emitted.has_value());
  EXPECT_THAT(r.explanation, HasSubstr("phi~"));
}

TEST(RealizableSynthesis, CommandLineCertificateOverridesTheModel) {
  const models::Model model = heading_with("dead_reckoning = [\"x\", \"y\"]\n");  // certificate "both"
  SynthesisOptions options;
  EXPECT_EQ(options.certificate_for(model), models::SynthesisCertificate::kBoth);
  // "both" keeps the paper's rule: a partial dead-reckoning structure is refused.
  EXPECT_THROW(synthesize(model, options), common::InputError);
  options.certificate = models::SynthesisCertificate::kRealizable;
  EXPECT_EQ(synthesize(model, options).outcome, SynthesisOutcome::kCertified);
  // The rows not dead-reckoned are searched under "realizable", so a sweep applies; under "both"
  // the dead-reckoning gains are fixed and there is nothing to sweep.
  options.sweep_margins = 4;
  EXPECT_NO_THROW(options.validate(model));
  options.certificate = models::SynthesisCertificate::kBoth;
  EXPECT_THROW(options.validate(model), common::InvalidOption);
}

// A model whose reader accepts dead reckoning with the leak objective (certificate "realizable")
// is bad input when --certificate asks for "both": those gains are fixed there.
TEST(RealizableSynthesis, LeakWithDeadReckoningUnderAnOverridingCertificateBothIsBadInput) {
  const models::Model model =
      heading_with("certificate = \"realizable\"\nobjective = \"leak\"\ndead_reckoning = [\"x\", \"y\"]\n");
  SynthesisOptions options;
  EXPECT_NO_THROW(options.validate(model));
  options.certificate = models::SynthesisCertificate::kBoth;
  try {
    options.validate(model);
    FAIL() << "accepted";
  } catch (const common::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("car_like_heading: synthesis.dead_reckoning: expected no "
                                    "objective = \"leak\" with it under certificate \"paper\" or \"both\""));
  }
}

}  // namespace
}  // namespace spoofguard::synth
