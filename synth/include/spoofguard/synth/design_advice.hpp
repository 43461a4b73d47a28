#pragma once
// What to change when spoofguard-synth refuses (docs/synth.md, "Advice"): the design quantities a
// user can change (the filter A_f, the sample time dt, the certificate asked for, which sensors are
// trusted), each change tried by running the whole synthesis on the changed model, in a fixed order
// of preference (not a measured distance),
// within a bounded number of trials and time; or why no such change can help (a state the sensors
// cannot see).
#include <string>
#include <vector>

#include "spoofguard/models/model.hpp"
#include "spoofguard/synth/synthesis.hpp"

namespace spoofguard::synth {

/// The refusals the advice runs on: no gains pass (kCheckFailed) or (27) infeasible (kInfeasible),
/// unless the leak objective refused (SynthesisReport::objective_refused).
bool advice_applies(const SynthesisReport& report);

/// A candidate change: what the trial reports, and the changed model and options it runs.
struct DesignChange {
  AdviceTrial trial;  ///< change, settings, option filled; the result fields empty
  models::Model model;
  SynthesisOptions options;
};

/// The candidate changes of `model` under `options`, in a fixed order of preference (docs/synth.md,
/// "Advice"):
/// A_f x 2, A_f x 1/2, dt x 1/2 with A_f x 2 (dt A_f kept), A_f x 4, dt x 1/2, the certificate
/// "realizable" (when "paper" or "both" is asked), then each attack channel trusted (q > 1). dt
/// changes only for car_like models whose options let dt change (a generic model's A is given for
/// its dt) and whose rho, beta and eta are "auto" (declared numbers hold for the declared dt); a dt
/// change keeps the sensors' sample periods in seconds ([sensors] sample_period), so with a slow
/// source every period in steps scales by 1 / dt_scale (without one, every channel stays at every
/// step, as the file without the key reads); a filter change whose (9) would not contract (rho(I - dt A_f) >= 1) is
/// left out. The
/// trials' options are `options` without the advice, the SDPA export, the sweep and the log.
std::vector<DesignChange> design_changes(const models::Model& model, const SynthesisOptions& options);

/// Why no change of A_f, dt, the certificate or the trusted sensors can make `model` certifiable,
/// or empty: an undetectable mode of (A, C) (verify's detectability check) stays an eigenvector of
/// G = Aa - M Ca and of the linear part of the joint error matrix for every gain, and none of those
/// changes touches (A, C). The sentence names the state and the sensor it needs.
std::string why_no_change_helps(const models::Model& model);

/// Runs the trials of design_changes in order until one certifies, options.advice.max_trials have
/// run, or options.advice.max_seconds have passed when the next would start; none when
/// why_no_change_helps says why. Throws what synthesize() throws for a bug (common::InternalError);
/// any other exception of a trial (bad input, numerical trouble, anything else) is its result. When
/// the change that certifies is the certificate "realizable", the conclusion says that the paper's
/// certificate (27) is given up.
DesignAdvice advise(const models::Model& model, const SynthesisOptions& options);

}  // namespace spoofguard::synth
