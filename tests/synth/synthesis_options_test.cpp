// Tests for SynthesisOptions::validate (synth/src/synthesis.cpp): every option synthesize() cannot
// use, alone or with the model it runs on, is a common::InvalidOption naming the field (never a
// command-line flag), raised before any work: synthesize() on a model it would otherwise reject
// at its first step (no outputs) raises the option's error, not the model's, and the solver log
// stays empty.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/synth/synthesis.hpp"

namespace spoofguard::synth {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

models::Model heading_with(const std::string& synthesis_table) {
  std::ifstream in(SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return models::parse_model(text + "\n[synthesis]\n" + synthesis_table, "heading_variant.toml");
}

struct BadOption {
  std::string what;                                    // for the failure message
  std::function<void(SynthesisOptions&)> set;          // makes the default options invalid
  std::string field;                                   // the field InvalidOption must name
  std::string expected;                                // a piece of what it must say
};

std::vector<BadOption> bad_options() {
  return {
      {"sweep_margins = -1", [](SynthesisOptions& o) { o.sweep_margins = -1; }, "SynthesisOptions::sweep_margins",
       "expected 0 (no sweep) or a number of margins in [2, 200], got -1"},
      {"sweep_margins = 1", [](SynthesisOptions& o) { o.sweep_margins = 1; }, "SynthesisOptions::sweep_margins",
       "got 1"},
      {"sweep_margins = 201", [](SynthesisOptions& o) { o.sweep_margins = 201; }, "SynthesisOptions::sweep_margins",
       "got 201"},
      {"leak_evaluations = 0", [](SynthesisOptions& o) { o.leak_evaluations = 0; }, "SynthesisOptions::leak_evaluations",
       "expected a number of COBYLA evaluations in [1, 1000000], got 0"},
      {"leak_evaluations = -3", [](SynthesisOptions& o) { o.leak_evaluations = -3; },
       "SynthesisOptions::leak_evaluations", "got -3"},
      {"leak_evaluations = 1000001", [](SynthesisOptions& o) { o.leak_evaluations = 1000001; },
       "SynthesisOptions::leak_evaluations", "got 1000001"},
      {"relative_gap = 0", [](SynthesisOptions& o) { o.solver_options.relative_gap = 0; },
       "SolverOptions::relative_gap", "expected 0 < relative_gap < 1, got 0"},
      {"relative_gap = 1", [](SynthesisOptions& o) { o.solver_options.relative_gap = 1; },
       "SolverOptions::relative_gap", "got 1"},
      {"relative_gap = nan", [](SynthesisOptions& o) { o.solver_options.relative_gap = kNaN; },
       "SolverOptions::relative_gap", "got nan"},
      {"absolute_gap = 0", [](SynthesisOptions& o) { o.solver_options.absolute_gap = 0; },
       "SolverOptions::absolute_gap", "expected a finite absolute_gap > 0, got 0"},
      {"absolute_gap = -1e-300", [](SynthesisOptions& o) { o.solver_options.absolute_gap = -1e-300; },
       "SolverOptions::absolute_gap", "got -1"},
      {"absolute_gap = inf", [](SynthesisOptions& o) { o.solver_options.absolute_gap = kInf; },
       "SolverOptions::absolute_gap", "got inf"},
      {"absolute_gap = nan", [](SynthesisOptions& o) { o.solver_options.absolute_gap = kNaN; },
       "SolverOptions::absolute_gap", "got nan"},
      {"max_iterations = 0", [](SynthesisOptions& o) { o.solver_options.max_iterations = 0; },
       "SolverOptions::max_iterations", "expected max_iterations >= 1, got 0"},
  };
}

// The field and the message of the InvalidOption `run` throws ("no InvalidOption" otherwise).
std::string invalid_option(const std::function<void()>& run, std::string* field = nullptr) {
  try {
    run();
  } catch (const common::InvalidOption& e) {
    if (field) *field = e.field();
    return e.what();
  } catch (const std::exception& e) {
    return std::string("another exception: ") + e.what();
  }
  return "no InvalidOption";
}

TEST(SynthesisOptions, DefaultsAndBoundariesAreValid) {
  EXPECT_NO_THROW(SynthesisOptions{}.validate());
  EXPECT_NO_THROW(SynthesisOptions{}.validate(heading_with("dead_reckoning = [\"x\", \"y\", \"phi\"]\n")));
  const std::vector<std::function<void(SynthesisOptions&)>> boundaries = {
      [](SynthesisOptions& o) { o.sweep_margins = 2; },
      [](SynthesisOptions& o) { o.sweep_margins = 200; },
      [](SynthesisOptions& o) { o.leak_evaluations = 1; },
      [](SynthesisOptions& o) { o.leak_evaluations = 1000000; },
      [](SynthesisOptions& o) { o.solver_options.relative_gap = 0.999; },
      [](SynthesisOptions& o) { o.solver_options.absolute_gap = 1e-300; },
      [](SynthesisOptions& o) { o.solver_options.max_iterations = 1; },
  };
  for (std::size_t i = 0; i < boundaries.size(); ++i) {
    SynthesisOptions options;
    boundaries[i](options);
    EXPECT_NO_THROW(options.validate()) << "boundary " << i;
  }
}

TEST(SynthesisOptions, EachInvalidOptionNamesItsField) {
  for (const BadOption& bad : bad_options()) {
    SynthesisOptions options;
    bad.set(options);
    std::string field;
    const std::string message = invalid_option([&] { options.validate(); }, &field);
    EXPECT_EQ(field, bad.field) << bad.what << ": " << message;
    EXPECT_THAT(message, HasSubstr(bad.field + ": expected ")) << bad.what;
    EXPECT_THAT(message, HasSubstr(bad.expected)) << bad.what;
    EXPECT_EQ(message.find("--"), std::string::npos) << bad.what << ": names a flag: " << message;
  }
}

// Model{} has no outputs: synthesize() would reject it as bad input at its first step, so an
// InvalidOption from it was raised before any work.
TEST(SynthesisOptions, SynthesizeChecksTheOptionsBeforeAnyWork) {
  const models::Model no_outputs;
  try {
    synthesize(no_outputs);
    FAIL() << "a model without outputs was accepted";
  } catch (const common::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("sensors: expected at least one output"));
  }
  for (const BadOption& bad : bad_options()) {
    SynthesisOptions options;
    bad.set(options);
    std::string field;
    const std::string message = invalid_option([&] { synthesize(no_outputs, options); }, &field);
    EXPECT_EQ(field, bad.field) << bad.what << ": " << message;
  }
}

// A margin sweep needs a margin: dead-reckoning gains are fixed. The rule needs the model, so only
// validate(model) and synthesize() see it; the solver never starts.
TEST(SynthesisOptions, SweepWithDeadReckoningNamesTheSweepField) {
  const models::Model dead = heading_with("dead_reckoning = [\"x\", \"y\", \"phi\"]\n");
  SynthesisOptions options;
  options.sweep_margins = 2;
  std::ostringstream solver_log;
  options.solver_options.log = &solver_log;
  EXPECT_NO_THROW(options.validate());
  std::string field;
  EXPECT_THAT(invalid_option([&] { options.validate(dead); }, &field),
              HasSubstr("SynthesisOptions::sweep_margins: expected a model without [synthesis] dead_reckoning "
                        "(dead-reckoning gains are fixed, there is no margin to sweep)"));
  EXPECT_EQ(field, "SynthesisOptions::sweep_margins");
  field.clear();
  const std::string message = invalid_option([&] { synthesize(dead, options); }, &field);
  EXPECT_EQ(field, "SynthesisOptions::sweep_margins") << message;
  EXPECT_EQ(message.find("--"), std::string::npos) << message;
  EXPECT_TRUE(solver_log.str().empty()) << solver_log.str();

  // Before the model's own first check, too.
  models::Model no_outputs;
  no_outputs.synthesis.dead_reckoning = {0};
  field.clear();
  invalid_option([&] { synthesize(no_outputs, options); }, &field);
  EXPECT_EQ(field, "SynthesisOptions::sweep_margins");
}

}  // namespace
}  // namespace spoofguard::synth
