// Tests for synth/src/leak_objective.cpp and the objectives of synthesize() (docs/synth.md,
// "Objectives"): the leak objective never leaks more than the margin objective, keeps (27)
// certified at the margin asked for, and its leak is what the runtime observer really leaks (the
// simulated leak of verify's check 7 on the record as written, an independent route).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/synth/synthesis.hpp"

namespace spoofguard::synth {
namespace {

std::string heading_text() {
  std::ifstream in(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

models::Model heading_with(const std::string& synthesis_table) {
  return models::parse_model(heading_text() + "\n[synthesis]\n" + synthesis_table, "heading_variant.toml");
}

// A small budget keeps the asan run short; every property tested holds for any budget (the best
// feasible point is kept), and a few hundred COBYLA steps already lower the leak.
SynthesisOptions short_search() {
  SynthesisOptions options;
  options.leak_evaluations = 300;
  return options;
}

double largest_simulated_leak(const SynthesisReport& r) {
  const verify::IdentifiabilityCheck& c = *r.verification->identifiability;
  return *std::max_element(c.simulated->leak.begin(), c.simulated->leak.end());
}

// What the provenance says of the objective, in the header ("//   objective:      ...") or the record
// ("objective": "..."), up to the end of its line or string.
std::string objective_text(const std::string& text, const std::string& opening) {
  const std::size_t at = text.find(opening);
  if (at == std::string::npos) return "";
  const std::size_t from = at + opening.size();
  return text.substr(from, text.find_first_of("\"\n", from) - from);
}

// The number in `text` after `label`, up to `end` (or the end of the text).
double number_after(const std::string& text, const std::string& label, const std::string& end = "") {
  const std::size_t at = text.find(label);
  if (at == std::string::npos) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t from = at + label.size();
  const std::size_t to = end.empty() ? text.size() : text.find(end, from);
  return common::text::parse(text.substr(from, to - from)).value_or(std::numeric_limits<double>::quiet_NaN());
}

class Objectives : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    margin_ = new SynthesisReport(synthesize(heading_with("objective = \"margin\"\n")));
    leak_ = new SynthesisReport(synthesize(heading_with("objective = \"leak\"\n"), short_search()));
  }
  static void TearDownTestSuite() {
    delete margin_;
    delete leak_;
  }
  static SynthesisReport* margin_;
  static SynthesisReport* leak_;
};
SynthesisReport* Objectives::margin_ = nullptr;
SynthesisReport* Objectives::leak_ = nullptr;

TEST_F(Objectives, BothAreCertifiedAndReportBothNumbers) {
  ASSERT_EQ(margin_->outcome, SynthesisOutcome::kCertified) << margin_->summary;
  ASSERT_EQ(leak_->outcome, SynthesisOutcome::kCertified) << leak_->summary;
  ASSERT_TRUE(margin_->margin_optimal && leak_->margin_optimal && leak_->leak_optimal);
  EXPECT_FALSE(margin_->leak_optimal.has_value());
  EXPECT_TRUE(margin_->margin_optimal->certified);
  EXPECT_TRUE(leak_->leak_optimal->certified);
  // The margin objective's design leaks: (27) forces a correction of x^ (docs/math.md 9.3).
  EXPECT_GT(margin_->margin_optimal->max_leak, 0.05);
  // The header and the record say which objective chose the gains and the (27) margin verify
  // certified on the record as written (6 significant digits: within 5e-6 relative of verify's number).
  for (const SynthesisReport* r : {margin_, leak_}) {
    ASSERT_TRUE(r->emitted.has_value());
    ASSERT_TRUE(r->verification.has_value());
    ASSERT_TRUE(r->verification->lmi.has_value());
    const double certified = r->verification->lmi->margin;
    for (const std::string& text : {objective_text(r->emitted->header_text, "//   objective:      "),
                                    objective_text(r->emitted->record_text, "\"objective\": \"")}) {
      EXPECT_EQ(text.rfind(r == margin_ ? "margin (the largest margin of (27)); " : "leak (the smallest largest leak, ", 0),
                0u)
          << text;
      EXPECT_NEAR(number_after(text, "(27) margin on the record "), certified, 5e-6 * std::abs(certified)) << text;
      if (r == leak_) {
        EXPECT_NEAR(number_after(text, "min_margin = ", ")"), leak_->min_margin, 5e-6 * leak_->min_margin) << text;
      }
    }
  }
}

TEST_F(Objectives, LeakObjectiveLeaksClearlyLessThanTheMarginObjective) {
  // The margin design's leak, measured on its written record by the runtime observer itself
  // (verify's simulated leak, not synth's projector): the reference the leak design must beat.
  const double margin_leak = largest_simulated_leak(*margin_);
  ASSERT_GT(margin_leak, 0.05);
  EXPECT_NEAR(margin_leak, margin_->margin_optimal->max_leak, verify::kLeakAgreementTolerance);
  // Not merely no worse than its start: at min_margin = half the certified margin the full search
  // takes the leak from 0.233 to 0.133 (docs/synth.md, 43 % less) and these 300 COBYLA steps to
  // 0.160 (31 % less, measured on 887811a). A fifth off is the bound: a search that does its job with
  // this budget meets it with a third of the measured reduction to spare (COBYLA's path may differ
  // by platform), while one that stays at, or near, its start fails it.
  EXPECT_LE(leak_->leak_optimal->max_leak, 0.8 * margin_leak);
  EXPECT_LE(largest_simulated_leak(*leak_), 0.8 * margin_leak);
  EXPECT_NEAR(largest_simulated_leak(*leak_), leak_->leak_optimal->max_leak, verify::kLeakAgreementTolerance);
}

TEST_F(Objectives, LeakObjectiveKeepsTheMarginAskedFor) {
  // Default: half the margin-optimal design's certified margin (verify's, with the nu written).
  ASSERT_TRUE(leak_->margin_optimal->certified);
  EXPECT_LT(leak_->margin_optimal->certified_margin, leak_->margin_optimal->margin);  // nu = t/2 costs margin
  EXPECT_EQ(leak_->min_margin, leak_->margin_optimal->certified_margin / 2);
  EXPECT_GE(leak_->leak_optimal->certified_margin, leak_->min_margin);
  // The record as written is certified by verify with at least min_margin.
  ASSERT_TRUE(leak_->verification->lmi.has_value());
  EXPECT_EQ(leak_->verification->lmi->verdict, verify::Verdict::kPass);
  EXPECT_GE(leak_->verification->lmi->margin, leak_->min_margin);
  // Under "both" (the default) min_margin is (27)'s, and Theorem R must hold on the same record too.
  EXPECT_EQ(leak_->required_certificate, models::SynthesisCertificate::kBoth);
  ASSERT_TRUE(leak_->verification->realizable.has_value());
  EXPECT_EQ(leak_->verification->realizable->verdict, verify::Verdict::kPass);
  EXPECT_EQ(leak_->leak_optimal->theorem, "2");
}

// min_margin is what verify certifies on the record as written, not the search's t (nu = 0).
TEST(LeakObjective, TheWrittenRecordIsCertifiedWithAtLeastMinMargin) {
  const SynthesisReport margin = synthesize(heading_with("objective = \"margin\"\n"));
  const double c = margin.margin_optimal->certified_margin;
  for (const double fraction : {0.5, 0.8}) {
    const double asked = fraction * c;
    const SynthesisReport r =
        synthesize(heading_with("objective = \"leak\"\nmin_margin = " + std::to_string(asked) + "\n"), short_search());
    ASSERT_EQ(r.outcome, SynthesisOutcome::kCertified) << r.summary;
    ASSERT_TRUE(r.verification && r.verification->lmi);
    EXPECT_EQ(r.verification->lmi->verdict, verify::Verdict::kPass);
    EXPECT_GE(r.verification->lmi->margin, r.min_margin) << fraction;
    EXPECT_GE(r.leak_optimal->certified_margin, r.min_margin) << fraction;
    EXPECT_LE(r.leak_optimal->max_leak, margin.margin_optimal->max_leak) << fraction;
  }
}

TEST(LeakObjective, ANearlyFullMarginLeavesLittleRoomAndStillNeverLeaksMore) {
  const SynthesisReport margin = synthesize(heading_with("objective = \"margin\"\n"));
  const double c = margin.margin_optimal->certified_margin;
  const SynthesisReport tight =
      synthesize(heading_with("objective = \"leak\"\nmin_margin = " + std::to_string(0.95 * c) + "\n"), short_search());
  ASSERT_EQ(tight.outcome, SynthesisOutcome::kCertified) << tight.summary;
  EXPECT_LE(tight.leak_optimal->max_leak, margin.margin_optimal->max_leak);
  EXPECT_GE(tight.verification->lmi->margin, tight.min_margin);
}

TEST(LeakObjective, MinMarginAboveTheLargestIsInfeasibleAndWritesNothing) {
  const SynthesisReport r = synthesize(heading_with("objective = \"leak\"\nmin_margin = 10\n"));
  EXPECT_EQ(r.outcome, SynthesisOutcome::kInfeasible);
  EXPECT_NE(r.summary.find("min_margin"), std::string::npos) << r.summary;
  EXPECT_FALSE(writes_output(r.outcome));
  // Below the search's largest t but above any certified margin (nu = t/2 costs about a third of t
  // here, docs/identifiability.md): no record can keep it, and none is written.
  const SynthesisReport margin = synthesize(heading_with("objective = \"margin\"\n"));
  const double asked = 0.9 * margin.margin_optimal->margin;
  const SynthesisReport above =
      synthesize(heading_with("objective = \"leak\"\nmin_margin = " + std::to_string(asked) + "\n"), short_search());
  EXPECT_EQ(above.outcome, SynthesisOutcome::kInfeasible) << above.summary;
  EXPECT_NE(above.summary.find("no leak-optimal gains keep the certified margin min_margin"), std::string::npos)
      << above.summary;
  EXPECT_FALSE(writes_output(above.outcome));
  EXPECT_FALSE(above.emitted.has_value());
}

// Keys that would be silently ignored: one message naming the file and the key.
TEST(LeakObjective, KeysThatWouldBeIgnoredAreInputErrors) {
  const auto message = [](const std::string& table) {
    try {
      heading_with(table);
    } catch (const common::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("min_margin = 0.01\n").find("heading_variant.toml: synthesis.min_margin: expected only with "
                                                "objective = \"leak\""),
            std::string::npos)
      << message("min_margin = 0.01\n");
  EXPECT_NE(message("objective = \"margin\"\nmin_margin = 0.01\n").find("synthesis.min_margin: expected only with"),
            std::string::npos);
  const std::string dead = "dead_reckoning = [\"x\", \"y\", \"phi\"]\n";
  EXPECT_NE(message(dead + "objective = \"leak\"\n")
                .find("heading_variant.toml: synthesis.dead_reckoning: expected no objective = \"leak\" with it"),
            std::string::npos)
      << message(dead + "objective = \"leak\"\n");
  EXPECT_NE(message(dead + "objective = \"leak\"\nmin_margin = 0.01\n").find("synthesis.dead_reckoning: expected no "
                                                                                 "objective = \"leak\""),
            std::string::npos);
  EXPECT_NE(message(dead + "min_margin = 0.01\n").find("synthesis.min_margin: expected only with"), std::string::npos);
  // A margin sweep with dead reckoning: the option's field is named.
  SynthesisOptions sweep;
  sweep.sweep_margins = 2;
  try {
    synthesize(heading_with(dead), sweep);
    FAIL() << "accepted";
  } catch (const common::InvalidOption& e) {
    EXPECT_EQ(e.field(), "SynthesisOptions::sweep_margins");
    EXPECT_NE(std::string(e.what()).find("expected a model without [synthesis] dead_reckoning"), std::string::npos)
        << e.what();
  }
}

TEST(LeakObjective, BadObjectiveIsAnInputErrorNamingTheKey) {
  try {
    heading_with("objective = \"fast\"\n");
    FAIL() << "accepted";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("synthesis.objective"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("\"margin\" or \"leak\""), std::string::npos) << e.what();
  }
  EXPECT_THROW(heading_with("min_margin = 0\n"), common::InputError);
}

TEST(LeakObjective, SweepGivesCertifiedPointsFromSmallToLargestMargin) {
  SynthesisOptions options = short_search();
  options.sweep_margins = 3;
  const SynthesisReport r = synthesize(heading_with("objective = \"margin\"\n"), options);
  ASSERT_EQ(r.tradeoff.size(), 3u);
  for (std::size_t i = 0; i < r.tradeoff.size(); ++i) {
    EXPECT_TRUE(r.tradeoff[i].certified) << i;
    // The certified margin (nu = t/2 written) is positive and below the search's t.
    EXPECT_GT(r.tradeoff[i].certified_margin, 0.0) << i;
    EXPECT_LT(r.tradeoff[i].certified_margin, r.tradeoff[i].margin) << i;
    EXPECT_GE(r.tradeoff[i].margin, r.margin_optimal->margin * static_cast<double>(i + 1) / 3 * (1 - 1e-12)) << i;
    EXPECT_LE(r.tradeoff[i].max_leak, r.margin_optimal->max_leak) << i;
  }
  EXPECT_EQ(r.tradeoff.back().margin, r.margin_optimal->margin);
  // Certified is not the same as useful: less margin buys a smaller leak.
  EXPECT_LT(r.tradeoff.front().max_leak, r.tradeoff.back().max_leak);
}

TEST(DeadReckoning, IsInfeasibleForcedByC1AndLeaksNothing) {
  const models::Model model = heading_with("dead_reckoning = [\"x\", \"y\", \"phi\"]\n");
  const SynthesisReport refused = synthesize(model);
  EXPECT_EQ(refused.outcome, SynthesisOutcome::kInfeasible);
  EXPECT_FALSE(writes_output(refused.outcome));
  ASSERT_TRUE(refused.dead_reckoning.has_value());
  EXPECT_LT(refused.dead_reckoning->margin, 0.0);
  EXPECT_FALSE(refused.dead_reckoning->certified);
  EXPECT_LE(refused.dead_reckoning->max_leak, 1e-14);
  EXPECT_NE(refused.explanation.find("c1"), std::string::npos) << refused.explanation;
  // The structure really is dead reckoning: no state row of K^-1 L^T.
  EXPECT_EQ((refused.K.inverse() * refused.L.transpose()).topRows(3).cwiseAbs().maxCoeff(), 0.0);

  SynthesisOptions consent;
  consent.accept_dead_reckoning = true;
  const SynthesisReport written = synthesize(model, consent);
  ASSERT_EQ(written.outcome, SynthesisOutcome::kNotCertified) << written.summary;
  ASSERT_TRUE(written.emitted.has_value());
  EXPECT_NE(written.emitted->header_text.find("NOT CERTIFIED"), std::string::npos);
  // verify on the record as written: (27) fails, and the runtime observer leaks nothing.
  const verify::VerificationReport& v = *written.verification;
  EXPECT_EQ(v.lmi->verdict, verify::Verdict::kFail);
  for (double l : v.identifiability->simulated->leak) EXPECT_LE(l, 1e-12);
  // The record's reason quotes the computed leak and the certificate's verdict, not fixed text.
  std::ostringstream leak_text;
  leak_text.precision(6);
  leak_text << written.dead_reckoning->max_leak;
  EXPECT_NE(written.emitted->record_text.find("cannot hold for them (forced c1 < 0), no solve; leak " + leak_text.str()),
            std::string::npos)
      << written.emitted->record_text;
}

TEST(DeadReckoning, PartialStructureAndUnknownStatesAreRefused) {
  EXPECT_THROW(synthesize(heading_with("dead_reckoning = [\"x\", \"y\"]\n")), common::InputError);
  try {
    heading_with("dead_reckoning = [\"x\", \"z\"]\n");
    FAIL() << "accepted";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("synthesis.dead_reckoning"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("x, y, phi"), std::string::npos) << e.what();
  }
  EXPECT_THROW(heading_with("dead_reckoning = [\"x\", \"x\"]\n"), common::InputError);
}

}  // namespace
}  // namespace spoofguard::synth
