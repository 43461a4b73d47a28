// Tests for synth/src/nlopt_guard.hpp (private, tested directly): an exception raised inside an NLopt
// callback reaches the caller as itself, so a common::InternalError in a search's objective still
// ends the tool with exit 3 (docs/design.md, "Error channels by layer"), instead of becoming a
// search that merely stopped. The second test shows why the guard is needed: NLopt's C++ wrapper on
// its own turns the same exception into a generic std::runtime_error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlopt.hpp>
#include <stdexcept>
#include <vector>

#include "../../synth/src/nlopt_guard.hpp"
#include "spoofguard/common/error.hpp"

namespace spoofguard::synth::detail {
namespace {

using ::testing::HasSubstr;

// x^2 + y^2 from (1, 1), whose callback throws an InternalError at its `fail_at`-th evaluation (0: never).
struct Bowl {
  int fail_at = 0;
  int evaluations = 0;
  CallbackGuard guard;
  double value(const double* x) {
    if (++evaluations == fail_at) throw common::InternalError("synth/test: a broken invariant in the objective");
    return x[0] * x[0] + x[1] * x[1];
  }
};

nlopt::opt bowl_optimizer(Bowl& bowl, bool guarded) {
  nlopt::opt opt(nlopt::LN_COBYLA, 2);
  opt.set_min_objective(guarded ? nlopt::func([](unsigned, const double* x, double*, void* data) {
                                    auto* b = static_cast<Bowl*>(data);
                                    return b->guard([&] { return b->value(x); });
                                  })
                                : nlopt::func([](unsigned, const double* x, double*, void* data) {
                                    return static_cast<Bowl*>(data)->value(x);
                                  }),
                        &bowl);
  opt.set_maxeval(200);
  opt.set_xtol_rel(1e-12);
  return opt;
}

TEST(NloptGuard, AnInternalErrorInTheObjectiveIsRethrownAsItself) {
  Bowl bowl;
  bowl.fail_at = 5;
  nlopt::opt opt = bowl_optimizer(bowl, true);
  std::vector<double> x{1.0, 1.0};
  double value = 0;
  try {
    optimize_guarded(opt, x, value, bowl.guard);
    FAIL() << "the error was swallowed";
  } catch (const common::InternalError& e) {
    EXPECT_THAT(e.what(), HasSubstr("a broken invariant in the objective"));
  }
  EXPECT_EQ(bowl.evaluations, 5);  // NLopt stopped at once
}

TEST(NloptGuard, WithoutTheGuardNloptTurnsTheErrorIntoAGenericFailure) {
  Bowl bowl;
  bowl.fail_at = 5;
  nlopt::opt opt = bowl_optimizer(bowl, false);
  std::vector<double> x{1.0, 1.0};
  double value = 0;
  bool internal_error = false, generic_failure = false;
  try {
    opt.optimize(x, value);
  } catch (const common::InternalError&) {
    internal_error = true;
  } catch (const std::runtime_error&) {
    generic_failure = true;
  }
  EXPECT_FALSE(internal_error);
  EXPECT_TRUE(generic_failure);
}

TEST(NloptGuard, AnUndisturbedSearchReturnsNloptsResult) {
  Bowl bowl;
  nlopt::opt opt = bowl_optimizer(bowl, true);
  std::vector<double> x{1.0, 1.0};
  double value = 1.0;
  const std::optional<nlopt::result> result = optimize_guarded(opt, x, value, bowl.guard);
  ASSERT_TRUE(result.has_value());
  EXPECT_GT(*result, 0);  // one of NLopt's successes
  EXPECT_LT(value, 1e-6);  // the bowl's minimum is 0 at the origin
}

}  // namespace
}  // namespace spoofguard::synth::detail
