#include "spoofguard/sim/simulation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/number_text.hpp"
#include "spoofguard/models/plant.hpp"
#include "spoofguard/models/printed_attack_update.hpp"
#include "spoofguard/models/runtime_gains.hpp"
#include "spoofguard/runtime/runtime.hpp"
#include "spoofguard/sim/disturbances.hpp"

namespace spoofguard::sim {

const std::vector<double>& SimulationResult::column(const std::string& name) const {
  for (std::size_t i = 0; i < column_names.size(); ++i) {
    if (column_names[i] == name) return columns[i];
  }
  throw common::InternalError("sim/simulation: no trajectory column named " + name);
}

void SimulationOptions::validate() const {
  if (record_detector_trace && !run_chi_square) {
    throw common::InvalidOption("SimulationOptions::record_detector_trace",
                                "false unless run_chi_square is true (the trace holds the anchor's statistic)");
  }
  const ChiSquareSettings& c = chi_square;
  if (c.window < 1) {
    throw common::InvalidOption("SimulationOptions::chi_square.window", "at least 1, got " + std::to_string(c.window));
  }
  if (!(c.false_alarm_probability > 0 && c.false_alarm_probability < 1)) {
    throw common::InvalidOption("SimulationOptions::chi_square.false_alarm_probability",
                                "a probability in (0, 1), got " + common::text::exact(c.false_alarm_probability));
  }
  const std::pair<const char*, double> process_noises[] = {
      {"SimulationOptions::chi_square.process_noise_position", c.process_noise_position},
      {"SimulationOptions::chi_square.process_noise_heading", c.process_noise_heading}};
  for (const auto& [field, value] : process_noises) {
    if (!(std::isfinite(value) && value >= 0)) {
      throw common::InvalidOption(field, "a finite standard deviation >= 0, got " + common::text::exact(value));
    }
  }
  if (!(std::isfinite(c.cusum_drift) && c.cusum_drift >= 0)) {
    throw common::InvalidOption("SimulationOptions::chi_square.cusum_drift",
                                "a finite drift >= 0, got " + common::text::exact(c.cusum_drift));
  }
  // R > 0 even for a noise-free scenario: the innovation covariance must stay invertible.
  if (!(std::isfinite(c.measurement_noise_floor) && c.measurement_noise_floor > 0)) {
    throw common::InvalidOption("SimulationOptions::chi_square.measurement_noise_floor",
                                "a finite standard deviation > 0, got " + common::text::exact(c.measurement_noise_floor));
  }
}

namespace {

constexpr int kStates = 3;               // car_like: x, y, phi
constexpr int kPathCapacity = 1 << 15;   // waypoints; the simulator holds the path on the heap

using Clock = std::chrono::steady_clock;

/// Column-wise trajectory log, in the CSV order of docs/simulation.md.
class Recorder {
 public:
  Recorder(int outputs, int attacks, std::size_t rows) {
    add("t");
    add("x"), add("y"), add("phi");
    for (int i = 1; i <= outputs; ++i) add("y" + std::to_string(i));
    add("x_hat"), add("y_hat"), add("phi_hat");
    for (int i = 1; i <= outputs; ++i) add("w" + std::to_string(i));
    for (int i = 1; i <= outputs; ++i) add("w" + std::to_string(i) + "_hat");
    for (int i = 1; i <= attacks; ++i) add("theta" + std::to_string(i));
    for (int i = 1; i <= attacks; ++i) add("theta" + std::to_string(i) + "_hat");
    for (const char* name : {"d", "psi", "d_fb", "psi_fb", "v", "delta", "alarm"}) add(name);
    for (auto& column : result_.columns) column.reserve(rows);
  }
  /// Appends one value to the next column of the current row.
  void push(double value) { result_.columns[next_++].push_back(value); }
  void end_row() { next_ = 0; }
  SimulationResult& result() { return result_; }

 private:
  void add(const std::string& name) {
    result_.column_names.push_back(name);
    result_.columns.emplace_back();
  }
  SimulationResult result_;
  std::size_t next_ = 0;
};

template <std::size_t K>
Eigen::VectorXd to_eigen(const std::array<double, K>& values) {
  Eigen::VectorXd result(static_cast<Eigen::Index>(K));
  for (std::size_t i = 0; i < K; ++i) result(static_cast<Eigen::Index>(i)) = values[i];
  return result;
}

/// z = [x; w] of (10).
template <typename StateLike, typename FilterLike>
Eigen::VectorXd augmented(const StateLike& x, const FilterLike& w) {
  const auto n = static_cast<Eigen::Index>(x.size()), m = static_cast<Eigen::Index>(w.size());
  Eigen::VectorXd z(n + m);
  for (Eigen::Index i = 0; i < n; ++i) z(i) = x[static_cast<std::size_t>(i)];
  for (Eigen::Index i = 0; i < m; ++i) z(n + i) = w[static_cast<std::size_t>(i)];
  return z;
}

double root_mean_square(double sum_of_squares, int count) {
  return count > 0 ? std::sqrt(sum_of_squares / count) : 0.0;
}

template <int Rows, int Cols>
Eigen::MatrixXd to_eigen(const double (&from)[Rows][Cols]) {
  Eigen::MatrixXd result(Rows, Cols);
  for (int r = 0; r < Rows; ++r) {
    for (int c = 0; c < Cols; ++c) result(r, c) = from[r][c];
  }
  return result;
}

/// The model data runtime gains carry must be the scenario's model, bit for bit (the emitter writes
/// 17 significant digits, so a header generated from this very model round-trips exactly).
class ModelComparison {
 public:
  explicit ModelComparison(const models::Scenario& scenario) : file_(scenario.model_file.string()) {}
  void value(const std::string& key, double in_gains, double in_model) const {
    if (!(in_gains == in_model)) {
      throw common::InputError(file_, key,
                               "expected the model the gains were generated from (" + common::text::exact(in_gains) +
                                   " in the gains), got " + common::text::exact(in_model));
    }
  }
  template <int Rows, int Cols>
  void matrix(const std::string& key, const double (&in_gains)[Rows][Cols], const Eigen::MatrixXd& in_model) const {
    for (int r = 0; r < Rows; ++r) {
      for (int c = 0; c < Cols; ++c) {
        value(key + "[" + std::to_string(r) + "][" + std::to_string(c) + "]", in_gains[r][c], in_model(r, c));
      }
    }
  }

 private:
  std::string file_;
};

template <int M, int Q>
void check_gains_match_model(const models::Scenario& scenario, const runtime::Gains<double, kStates, M, Q>& gains) {
  const models::Model& model = scenario.model;
  const ModelComparison compare(scenario);
  compare.value("model.dt", gains.dt, model.dt);
  compare.matrix("linear.A", gains.A, model.A);
  compare.matrix("sensors.C", gains.C, model.C);
  compare.matrix("sensors.Phi", gains.Phi, model.Phi);
  compare.matrix("sensors.A_f (as dt A_f)", gains.A_ft, models::augment(model).A_ft);
  compare.value("vehicle.wheelbase", gains.vehicle.wheelbase, model.vehicle.wheelbase);
  compare.value("vehicle.v_max", gains.vehicle.v_max, model.vehicle.v_max);
  compare.value("vehicle.delta_max", gains.vehicle.delta_max, model.vehicle.delta_max);
  compare.value("vehicle.k_d", gains.controller.k_d, model.vehicle.k_d);
  compare.value("vehicle.k_psi", gains.controller.k_psi, model.vehicle.k_psi);
  compare.value("alarm.threshold", gains.alarm.threshold, model.alarm.threshold);
  compare.value("alarm.clear_threshold", gains.alarm.clear_threshold, model.alarm.clear_threshold);
  compare.value("alarm.on_steps", gains.alarm.on_steps, model.alarm.on_steps);
  compare.value("alarm.off_steps", gains.alarm.off_steps, model.alarm.off_steps);
}

/// The matrices the simulator needs beside the runtime (C^+ for measurement feedback, the gains of
/// the printed (22)), read back from the runtime gains, so both entries run the very same numbers.
template <int M, int Q>
models::ObserverMatrices matrices_of(const runtime::Gains<double, kStates, M, Q>& gains) {
  models::ObserverMatrices matrices;
  matrices.correction_gain = to_eigen(gains.correction_gain);
  matrices.attack_gain = to_eigen(gains.attack_gain);
  matrices.initial_state_map = to_eigen(gains.initial_state_map);
  return matrices;  // xi is not carried by the runtime and not needed here
}

/// Replay/freeze of the attacked outputs (rows of Phi that are not zero) from scenario.replay_start.
class Replay {
 public:
  explicit Replay(const models::Scenario& scenario)
      : start_(scenario.replay_start), phi_pinv_(scenario.model.Phi.completeOrthogonalDecomposition().pseudoInverse()) {
    const Eigen::MatrixXd& phi = scenario.model.Phi;
    attacked_.resize(phi.rows());
    for (Eigen::Index i = 0; i < phi.rows(); ++i) attacked_[i] = phi.row(i).cwiseAbs().maxCoeff() > 0;
  }
  /// Replaces the attacked rows of y by the frozen sample from the start on; theta becomes the
  /// attack this amounts to, Phi^+ (y - C x) on the attacked rows.
  void apply(double t, const Eigen::VectorXd& cx, Eigen::VectorXd& y, Eigen::VectorXd& theta) {
    if (!(t >= start_)) return;
    if (frozen_.size() == 0) frozen_ = y;
    Eigen::VectorXd offset = Eigen::VectorXd::Zero(y.size());
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      if (!attacked_[static_cast<std::size_t>(i)]) continue;
      y(i) = frozen_(i);
      offset(i) = frozen_(i) - cx(i);
    }
    theta = phi_pinv_ * offset;
  }

 private:
  double start_;
  Eigen::MatrixXd phi_pinv_;
  std::vector<bool> attacked_;
  Eigen::VectorXd frozen_;
};

/// The scenario's waypoints in a runtime path on the heap (kPathCapacity waypoints is too large for
/// the stack); the control loop and the true-error tracker hold references to it.
std::unique_ptr<runtime::Path<double, kPathCapacity>> make_path(const models::Scenario& scenario) {
  auto path = std::make_unique<runtime::Path<double, kPathCapacity>>();
  for (const auto& waypoint : scenario.path.waypoints) {
    if (!path->push_back(waypoint.x(), waypoint.y())) {
      throw common::InputError(scenario.source.string(), "path",
                               "expected at most " + std::to_string(kPathCapacity) +
                                   " waypoints after expansion, got " +
                                   std::to_string(scenario.path.waypoints.size()));
    }
  }
  path->set_closed(scenario.path.closed);
  return path;
}

/// The whole-run figures of docs/simulation.md, summed one step at a time.
class MetricsAccumulator {
 public:
  MetricsAccumulator(int attacks, double onset) : onset_(onset), sum_theta2_(static_cast<std::size_t>(attacks), 0.0) {
    metrics_.rmse_theta.assign(static_cast<std::size_t>(attacks), 0.0);
  }

  /// The true errors, the attack estimate and the alarm of step k.
  template <typename AttackEstimate>
  void add_step(double t, const runtime::PathProjection<double>& truth, const Eigen::VectorXd& theta,
                const AttackEstimate& theta_hat, bool alarm) {
    sum_d2_ += truth.d * truth.d;
    sum_psi2_ += truth.psi * truth.psi;
    for (std::size_t i = 0; i < sum_theta2_.size(); ++i) {
      const double error = theta(static_cast<Eigen::Index>(i)) - theta_hat[i];
      sum_theta2_[i] += error * error;
    }
    if (t >= onset_) {
      metrics_.max_abs_d_after_onset = std::max(metrics_.max_abs_d_after_onset, std::abs(truth.d));
      if (alarm && !metrics_.alarm_delay_s) metrics_.alarm_delay_s = t - onset_;
    } else if (alarm) {
      ++metrics_.false_alarm_steps;
      if (!metrics_.first_false_alarm_s) metrics_.first_false_alarm_s = t;
    }
  }
  /// The anchor's statistic after sample k (NaN while undefined or not run).
  void add_anchor(double t, double statistic, double threshold) {
    if (!(statistic > threshold)) return;
    if (t >= onset_) {
      if (!metrics_.chi_square_delay_s) metrics_.chi_square_delay_s = t - onset_;
    } else if (!metrics_.chi_square_first_false_alarm_s) {
      metrics_.chi_square_first_false_alarm_s = t;
    }
  }
  void add_rejected_measurement() { ++metrics_.measurement_rejected_steps; }
  void set_path_end_reached() { metrics_.path_end_reached = true; }

  SimulationMetrics finish(int steps, Clock::duration loop_time, Clock::duration runtime_time) {
    metrics_.sim_wall_s = std::chrono::duration<double>(loop_time).count();
    metrics_.steps = steps;
    metrics_.mean_step_ns = std::chrono::duration<double, std::nano>(runtime_time).count() / steps;
    metrics_.rmse_d = root_mean_square(sum_d2_, steps);
    metrics_.rmse_psi = root_mean_square(sum_psi2_, steps);
    for (std::size_t i = 0; i < sum_theta2_.size(); ++i) metrics_.rmse_theta[i] = root_mean_square(sum_theta2_[i], steps);
    // Overflowing inputs (an attack of 1e308 m, a start at 1e300 m) must not end as a silent null.
    bool finite = std::isfinite(metrics_.rmse_d) && std::isfinite(metrics_.rmse_psi) &&
                  std::isfinite(metrics_.max_abs_d_after_onset);
    for (double value : metrics_.rmse_theta) finite = finite && std::isfinite(value);
    if (!finite) {
      throw common::NumericalError("the run's metrics are not finite (overflow): check the scenario's "
                                   "initial_state and attack amplitudes");
    }
    return metrics_;
  }

 private:
  double onset_;
  SimulationMetrics metrics_;
  double sum_d2_ = 0, sum_psi2_ = 0;
  std::vector<double> sum_theta2_;
};

/// One run of a scenario: the plant and its disturbances around runtime::ControlLoop, which makes
/// every decision and every observer step (docs/simulation.md, "One step k"):
///
///   decide on x^_k (or the measured pose) -> record row k -> plant over [k, k+1]
///   -> odometry measured over [k, k+1] -> observe(y_k, odometry) -> printed (22) override (oracle)
///
/// the numbers of the firmware's odometry tick (control_loop.hpp), which does the observe at k+1.
template <int M, int Q>
class ClosedLoop {
 public:
  using Loop = runtime::ControlLoop<double, kStates, M, Q, kPathCapacity>;

  ClosedLoop(const models::Scenario& scenario, const runtime::Gains<double, kStates, M, Q>& gains,
             const SimulationOptions& options)
      : scenario_(scenario),
        model_(scenario.model),
        options_(options),
        matrices_(matrices_of(gains)),
        gains_(gains),
        path_(make_path(scenario)),
        true_tracker_(*path_),
        loop_(gains_, *path_),
        steps_(static_cast<int>(std::floor(scenario.duration / scenario.model.dt + 1e-9)) + 1),
        disturbances_(scenario),
        replay_(scenario),
        chi_square_(scenario.model, scenario.noise_std, options.chi_square,
                    sim::AnchorErrors{scenario.odometry, std::abs(scenario.plant_wheelbase / scenario.model.vehicle.wheelbase - 1),
                                      scenario.initial_estimate_error.size() == 3 ? scenario.initial_estimate_error.head(2).norm() : 0.0,
                                      scenario.initial_estimate_error.size() == 3 ? std::abs(scenario.initial_estimate_error(2)) : 0.0},
                    scenario.integration == models::Integration::kRk4),
        oracle_(scenario.attack_update == models::AttackUpdate::kOracle),
        printed_update_(scenario.model, matrices_),
        recorder_(M, Q, options.record_trajectory ? static_cast<std::size_t>(steps_) : 0),
        metrics_(Q, scenario.attack_onset()),
        x_(scenario.initial_state),
        // The true w of (9) (noise-free), tracked for the oracle mode only: at rest, w_0 = C x_0 + Phi theta_0.
        w_true_(model_.C * x_ + model_.Phi * scenario.attack_at(0.0)) {
    if (options_.record_detector_trace) {
      DetectorTrace& trace = recorder_.result().trace;
      trace.theta_hat_norm.reserve(static_cast<std::size_t>(steps_));
      trace.chi_square.reserve(static_cast<std::size_t>(steps_));
      trace.cusum.reserve(static_cast<std::size_t>(steps_));
      trace.chi_square_threshold = chi_square_.threshold();
    }
  }
  // loop_ points at gains_ and *path_ of this object: a copy or move would point at the old one's.
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;
  ClosedLoop(ClosedLoop&&) = delete;
  ClosedLoop& operator=(ClosedLoop&&) = delete;
  ~ClosedLoop() = default;

  SimulationResult run() {
    const auto loop_start = Clock::now();
    const double dt = model_.dt;
    int step = 0;
    for (; step < steps_; ++step) {
      const double t = step * dt;
      Eigen::VectorXd theta = scenario_.attack_at(t);
      const Eigen::VectorXd y = measure(step, t, theta);
      const typename Loop::OutputVector measurement = to_output(y);
      if (step == 0) start(measurement);

      const runtime::TickResult<double> decision = timed([&] { return decide(y); });
      const runtime::PathProjection<double> truth = true_projection(t);
      const auto& theta_hat = loop_.observer().attack_estimate();
      if (options_.record_trajectory) record(t, y, theta, truth, decision);
      metrics_.add_step(t, truth, theta, theta_hat, decision.alarm);
      if (options_.record_detector_trace) recorder_.result().trace.theta_hat_norm.push_back(norm(theta_hat));

      const bool path_end = decision.follower == runtime::StepStatus::kPathEnd;
      const Eigen::Vector2d applied(decision.command.v, decision.command.delta);
      // The interval [k, k+1]: the plant moves with the applied input, the odometry measures it.
      // At an open path's end the run stops here; the last observer step still counts its sample.
      const Eigen::VectorXd x_next =
          path_end ? x_
                   : models::plant_step(model_, scenario_.integration, scenario_.rk4_substeps,
                                        scenario_.plant_wheelbase, x_, applied);
      const Eigen::Vector2d odometry = disturbances_.measured_input(applied);
      run_anchor(t, y, odometry);

      // The printed (22) needs z^_k and theta^_k from before the step; only the oracle mode pays for them.
      Eigen::VectorXd z_hat, theta_hat_before;
      if (oracle_) {
        z_hat = augmented(loop_.observer().state_estimate(), loop_.observer().filter_estimate());
        theta_hat_before = to_eigen(theta_hat);
      }
      observe(t, measurement, odometry);
      if (path_end) {
        metrics_.set_path_end_reached();
        ++step;
        break;
      }
      if (oracle_) override_attack_estimate(t, theta, theta_hat_before, z_hat, x_next, applied);
      x_ = x_next;
    }
    SimulationResult& result = recorder_.result();
    result.metrics = metrics_.finish(step, Clock::now() - loop_start, runtime_time_);
    if (options_.record_trajectory) {
      for (const auto& waypoint : scenario_.path.waypoints) {
        result.path_x.push_back(waypoint.x());
        result.path_y.push_back(waypoint.y());
      }
    }
    return std::move(result);
  }

 private:
  /// One step's disturbances: y_k = C x_k + Phi theta_k (8), noise, replay of the attacked outputs
  /// (theta becomes the attack this amounts to), a dropout (all NaN), the channels with no sample at
  /// this step (their period and phase, their own dropouts: NaN).
  Eigen::VectorXd measure(int step, double t, Eigen::VectorXd& theta) {
    const Eigen::VectorXd cx = model_.C * x_;
    Eigen::VectorXd y = cx + model_.Phi * theta;  // (8)
    disturbances_.add_measurement_noise(y);
    replay_.apply(t, cx, y, theta);
    if (disturbances_.dropped(step)) y.setConstant(std::numeric_limits<double>::quiet_NaN());
    disturbances_.remove_unsampled(step, y);
    return y;
  }

  /// k = 0: the loop starts from y_0 and the scenario's prior; an unknown start moves x^_0 by the
  /// declared error (w^_0 = C x^_0, as start() keeps it); the anchor starts from the same x^_0.
  void start(const typename Loop::OutputVector& y0) {
    std::array<double, kStates> prior{};
    for (int i = 0; i < kStates; ++i) prior[i] = scenario_.initial_prior(i);
    if (loop_.start(y0, prior) != runtime::StepStatus::kOk) {
      throw common::NumericalError("observer initialization rejected the first measurement");
    }
    auto& observer = loop_.observer();
    if (!scenario_.initial_estimate_error.isZero(0)) {
      std::array<double, kStates> start = observer.state_estimate();
      for (int i = 0; i < kStates; ++i) start[i] += scenario_.initial_estimate_error(i);
      const Eigen::VectorXd c_start = model_.C * to_eigen(start);
      std::array<double, M> w_hat{};
      for (int i = 0; i < M; ++i) w_hat[i] = c_start(i);
      if (observer.set_state(start, observer.filter_state(), w_hat, observer.attack_estimate()) !=
          runtime::StepStatus::kOk) {
        throw common::NumericalError("the initial estimate error made the estimate non-finite");
      }
    }
    chi_square_.initialize(to_eigen(observer.state_estimate()));
  }

  /// The loop's decision: on x^_k (observer feedback), or on the state fed back from the
  /// measurement: measured components from y, the others from the truth (an unattacked sensor, e.g.
  /// the heading of the paper's setup): x_fb = x + C^+ (y - C x).
  runtime::TickResult<double> decide(const Eigen::VectorXd& y) {
    if (scenario_.feedback == models::Feedback::kObserver) return loop_.decide();
    const Eigen::VectorXd from_measurement = x_ + matrices_.initial_state_map * (y - model_.C * x_);
    std::array<double, kStates> pose{};
    for (int i = 0; i < kStates; ++i) pose[i] = from_measurement(i);
    return loop_.decide(pose);
  }

  /// observe(y_k, odometry over [k, k+1]): a dropped sample (every channel NaN) predicts only and
  /// is counted; channels not sampled at this step are skipped alone (kMeasurementPartial).
  void observe(double t, const typename Loop::OutputVector& y, const Eigen::Vector2d& odometry) {
    const runtime::StepStatus status = timed([&] { return loop_.observe(y, {odometry(0), odometry(1)}); });
    if (status == runtime::StepStatus::kMeasurementNotFinite) {
      metrics_.add_rejected_measurement();
    } else if (!runtime::observer_stepped(status)) {
      throw common::NumericalError("observer step failed at t = " + common::text::number(t, 6));
    }
  }

  /// The true errors d, psi against the nearest point of the whole path: a full search every step
  /// (the runtime's tracker is local by design and follows the segment it locked on, which is what
  /// the controller wants but not what "distance to the path" means once the vehicle is far off).
  runtime::PathProjection<double> true_projection(double t) {
    runtime::PathProjection<double> truth;
    true_tracker_.reset();
    if (true_tracker_.project(x_(0), x_(1), x_(2), truth) != runtime::StepStatus::kOk) {
      throw common::NumericalError("the true state left the finite range at t = " + common::text::number(t, 6));
    }
    return truth;
  }

  /// The chi-square anchor on y_k and the odometry of [k, k+1] (its prediction to k+1).
  void run_anchor(double t, const Eigen::VectorXd& y, const Eigen::Vector2d& odometry) {
    const double statistic =
        options_.run_chi_square ? chi_square_.step(y, odometry) : std::numeric_limits<double>::quiet_NaN();
    metrics_.add_anchor(t, statistic, chi_square_.threshold());
    if (options_.record_detector_trace) {
      recorder_.result().trace.chi_square.push_back(statistic);
      recorder_.result().trace.cusum.push_back(chi_square_.cusum());
    }
  }

  /// Printed (22): replace the realizable theta^_{k+1} of the observer step by the one computed from
  /// the truth (the oracle mode of docs/scenarios.md).
  void override_attack_estimate(double t, const Eigen::VectorXd& theta, const Eigen::VectorXd& theta_hat_before,
                                const Eigen::VectorXd& z_hat, const Eigen::VectorXd& x_next, const Eigen::Vector2d& u) {
    auto& observer = loop_.observer();
    const Eigen::VectorXd w_true_next = printed_update_.next_filter_state(w_true_, x_, theta);
    const Eigen::VectorXd theta_next =
        printed_update_.next(theta_hat_before, augmented(x_, w_true_), z_hat, augmented(x_next, w_true_next),
                             augmented(observer.state_estimate(), observer.filter_estimate()), u);
    std::array<double, Q> theta_override{};
    for (int i = 0; i < Q; ++i) theta_override[i] = theta_next(i);
    if (observer.set_state(observer.state_estimate(), observer.filter_state(), observer.filter_estimate(),
                           theta_override) != runtime::StepStatus::kOk) {
      throw common::NumericalError("printed (22) gave a non-finite attack estimate at t = " + common::text::number(t, 6));
    }
    w_true_ = w_true_next;
  }

  /// Row k of trajectory.csv, in the column order of the Recorder.
  void record(double t, const Eigen::VectorXd& y, const Eigen::VectorXd& theta,
              const runtime::PathProjection<double>& truth, const runtime::TickResult<double>& decision) {
    const auto& observer = loop_.observer();
    recorder_.push(t);
    for (int i = 0; i < kStates; ++i) recorder_.push(x_(i));
    for (int i = 0; i < M; ++i) recorder_.push(y(i));
    for (int i = 0; i < kStates; ++i) recorder_.push(observer.state_estimate()[i]);
    for (int i = 0; i < M; ++i) recorder_.push(observer.filter_state()[i]);
    for (int i = 0; i < M; ++i) recorder_.push(observer.filter_estimate()[i]);
    for (int i = 0; i < Q; ++i) recorder_.push(theta(i));
    for (int i = 0; i < Q; ++i) recorder_.push(observer.attack_estimate()[i]);
    recorder_.push(truth.d);
    recorder_.push(truth.psi);
    recorder_.push(decision.projection.d);
    recorder_.push(decision.projection.psi);
    recorder_.push(decision.command.v);
    recorder_.push(decision.command.delta);
    recorder_.push(decision.alarm ? 1.0 : 0.0);
    recorder_.end_row();
  }

  /// Runs f and adds its wall time to the runtime's share (mean_step_ns).
  template <typename F>
  auto timed(F&& f) {
    const auto start = Clock::now();
    auto value = f();
    runtime_time_ += Clock::now() - start;
    return value;
  }

  static typename Loop::OutputVector to_output(const Eigen::VectorXd& y) {
    typename Loop::OutputVector out{};
    for (int i = 0; i < M; ++i) out[static_cast<std::size_t>(i)] = y(i);
    return out;
  }
  template <typename AttackEstimate>
  static double norm(const AttackEstimate& theta_hat) {
    double norm2 = 0;
    for (int i = 0; i < Q; ++i) norm2 += theta_hat[i] * theta_hat[i];
    return std::sqrt(norm2);
  }

  const models::Scenario& scenario_;
  const models::Model& model_;
  const SimulationOptions& options_;
  const models::ObserverMatrices matrices_;
  const runtime::Gains<double, kStates, M, Q> gains_;  // loop_ refers to it: the caller's may be a temporary
  const std::unique_ptr<runtime::Path<double, kPathCapacity>> path_;
  runtime::PathTracker<double, kPathCapacity> true_tracker_;
  Loop loop_;
  const int steps_;
  Disturbances disturbances_;
  Replay replay_;
  ChiSquareDetector chi_square_;
  const bool oracle_;
  const models::PrintedAttackUpdate printed_update_;
  Recorder recorder_;
  MetricsAccumulator metrics_;
  Eigen::VectorXd x_;
  Eigen::VectorXd w_true_;
  Clock::duration runtime_time_{};
};

template <int M, int Q>
SimulationResult run(const models::Scenario& scenario, const runtime::Gains<double, kStates, M, Q>& gains,
                     const SimulationOptions& options) {
  return ClosedLoop<M, Q>(scenario, gains, options).run();
}

template <int M, int Q>
SimulationResult run_from_matrices(const models::Scenario& scenario, const models::ObserverMatrices& matrices,
                                   const SimulationOptions& options) {
  return run<M, Q>(scenario, models::make_runtime_gains<double, kStates, M, Q>(scenario.model, matrices), options);
}

template <int M>
SimulationResult dispatch_attacks(const models::Scenario& scenario, const models::ObserverMatrices& matrices,
                                  const SimulationOptions& options) {
  switch (scenario.model.q()) {
    case 1: return run_from_matrices<M, 1>(scenario, matrices, options);
    case 2: return run_from_matrices<M, 2>(scenario, matrices, options);
    case 3: return run_from_matrices<M, 3>(scenario, matrices, options);
    default: break;
  }
  throw common::InputError(scenario.model_file.string(), "sensors.Phi",
                           "expected 1 to 3 attack channels (columns) for the simulator, got " +
                               std::to_string(scenario.model.q()));
}

void require_car_like(const models::Scenario& scenario) {
  if (scenario.model.kind != models::ModelKind::kCarLike) {
    throw common::InputError(scenario.model_file.string(), "model.kind",
                             "expected \"car_like\" (the simulator drives a car-like vehicle)");
  }
}

}  // namespace

template <int M, int Q>
SimulationResult simulate(const models::Scenario& scenario, const runtime::Gains<double, 3, M, Q>& gains,
                          const SimulationOptions& options) {
  options.validate();
  require_car_like(scenario);
  const models::Model& model = scenario.model;
  if (model.n() != kStates) {
    throw common::InputError(scenario.model_file.string(), "linear.A",
                             "expected " + std::to_string(kStates) + " states (the gains are for a car-like vehicle), got " +
                                 std::to_string(model.n()));
  }
  if (model.m() != M) {
    throw common::InputError(scenario.model_file.string(), "sensors.C",
                             "expected " + std::to_string(M) + " outputs (rows), as the gains have, got " +
                                 std::to_string(model.m()));
  }
  if (model.q() != Q) {
    throw common::InputError(scenario.model_file.string(), "sensors.Phi",
                             "expected " + std::to_string(Q) + " attack channels (columns), as the gains have, got " +
                                 std::to_string(model.q()));
  }
  check_gains_match_model(scenario, gains);
  return run<M, Q>(scenario, gains, options);
}

#define SPOOFGUARD_SIMULATE_INSTANCE(M, Q) \
  template SimulationResult simulate<M, Q>(const models::Scenario&, const runtime::Gains<double, 3, M, Q>&, \
                                           const SimulationOptions&);
SPOOFGUARD_SIMULATE_INSTANCE(1, 1)
SPOOFGUARD_SIMULATE_INSTANCE(1, 2)
SPOOFGUARD_SIMULATE_INSTANCE(1, 3)
SPOOFGUARD_SIMULATE_INSTANCE(2, 1)
SPOOFGUARD_SIMULATE_INSTANCE(2, 2)
SPOOFGUARD_SIMULATE_INSTANCE(2, 3)
SPOOFGUARD_SIMULATE_INSTANCE(3, 1)
SPOOFGUARD_SIMULATE_INSTANCE(3, 2)
SPOOFGUARD_SIMULATE_INSTANCE(3, 3)
#undef SPOOFGUARD_SIMULATE_INSTANCE

SimulationResult simulate(const models::Scenario& scenario, const models::GainsRecord& gains,
                          const SimulationOptions& options) {
  options.validate();
  require_car_like(scenario);
  const models::Model& model = scenario.model;
  const models::ObserverMatrices matrices = models::derive_observer_matrices(model, gains.K, gains.L, gains.Q);
  switch (model.m()) {
    case 1: return dispatch_attacks<1>(scenario, matrices, options);
    case 2: return dispatch_attacks<2>(scenario, matrices, options);
    case 3: return dispatch_attacks<3>(scenario, matrices, options);
    default: break;
  }
  throw common::InputError(scenario.model_file.string(), "sensors.C",
                           "expected 1 to 3 outputs (rows) for the simulator, got " + std::to_string(model.m()));
}

}  // namespace spoofguard::sim
