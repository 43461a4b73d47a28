#include "spoofguard/sim/simulation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>

#include "spoofguard/models/printed_attack_update.hpp"
#include "spoofguard/models/runtime_gains.hpp"
#include "spoofguard/common/error.hpp"
#include "spoofguard/models/plant.hpp"
#include "spoofguard/runtime/runtime.hpp"

namespace spoofguard::sim {

const std::vector<double>& SimulationResult::column(const std::string& name) const {
  for (std::size_t i = 0; i < column_names.size(); ++i) {
    if (column_names[i] == name) return columns[i];
  }
  throw std::out_of_range("no trajectory column named " + name);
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

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

/// The model data runtime gains carry must be the scenario's model, bit for bit (the emitter writes
/// 17 significant digits, so a header generated from this very model round-trips exactly).
class ModelComparison {
 public:
  explicit ModelComparison(const models::Scenario& scenario) : file_(scenario.model_file.string()) {}
  void value(const std::string& key, double in_gains, double in_model) const {
    if (!(in_gains == in_model)) {
      throw common::InputError(file_, key,
                               "expected the model the gains were generated from (" + number(in_gains) +
                                   " in the gains), got " + number(in_model));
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

/// The random disturbances of a scenario, each from its own stream of the scenario seed, so that
/// switching one on does not change the samples of another.
class Disturbances {
 public:
  explicit Disturbances(const models::Scenario& scenario)
      : scenario_(scenario),
        measurement_(scenario.noise_seed),
        dropout_(stream(scenario.noise_seed, 1)),
        odometry_(stream(scenario.noise_seed, 2)) {}

  void add_measurement_noise(Eigen::VectorXd& y) {
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      if (scenario_.noise_std(i) > 0) y(i) += scenario_.noise_std(i) * measurement_normal_(measurement_);
    }
  }
  /// True when the sample of this step is lost (a burst of dropouts started at this or an earlier step).
  bool dropped(int step) {
    if (scenario_.dropouts.rate <= 0 || step == 0) return false;  // the observer initializes from y_0
    if (dropout_left_ == 0 && uniform_(dropout_) < scenario_.dropouts.rate) dropout_left_ = scenario_.dropouts.burst_steps;
    if (dropout_left_ == 0) return false;
    --dropout_left_;
    return true;
  }
  /// What the odometry reports for the applied input u = (v, delta).
  Eigen::Vector2d measured_input(const Eigen::Vector2d& u) {
    const models::OdometryError& e = scenario_.odometry;
    if (!e.any()) return u;
    Eigen::Vector2d measured((1.0 + e.speed_scale_error) * u(0), u(1) + e.steering_bias);
    if (e.speed_noise_std > 0) measured(0) += e.speed_noise_std * odometry_normal_(odometry_);
    if (e.steering_noise_std > 0) measured(1) += e.steering_noise_std * odometry_normal_(odometry_);
    return measured;
  }

 private:
  static std::mt19937_64 stream(std::uint64_t seed, std::uint64_t kind) {
    std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                           static_cast<std::uint32_t>(kind)};
    return std::mt19937_64(sequence);
  }
  const models::Scenario& scenario_;
  std::mt19937_64 measurement_, dropout_, odometry_;
  // One distribution per stream: std::normal_distribution caches the second value of each pair it
  // draws, so a shared one would hand a sample of one stream to the other.
  std::normal_distribution<double> measurement_normal_{0.0, 1.0}, odometry_normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  int dropout_left_ = 0;
};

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

template <int M, int Q>
SimulationResult run(const models::Scenario& scenario, const runtime::Gains<double, kStates, M, Q>& gains,
                     const SimulationOptions& options) {
  const models::Model& model = scenario.model;
  const models::ObserverMatrices matrices = matrices_of(gains);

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
  // The true errors d, psi are against the nearest point of the whole path: a full search every
  // step (the runtime's tracker is local by design and follows the segment it locked on, which is
  // what the controller wants but not what "distance to the path" means once the vehicle is far off).
  runtime::PathTracker<double, kPathCapacity> true_tracker(*path);
  runtime::PathFollower<double, kPathCapacity> follower(*path, gains.vehicle, gains.controller);
  runtime::Observer<double, kStates, M, Q> observer(gains);
  runtime::AttackAlarm<double> alarm(gains.alarm);

  const double dt = model.dt;
  const int steps = static_cast<int>(std::floor(scenario.duration / dt + 1e-9)) + 1;
  const double onset = scenario.attack_onset();
  // The state fed back from the measurement: measured components from y, the others from the
  // truth (an unattacked sensor, e.g. the heading of the paper's setup): x_fb = x + C^+ (y - C x).
  const Eigen::MatrixXd& state_map = matrices.initial_state_map;

  Disturbances disturbances(scenario);
  Replay replay(scenario);
  ChiSquareDetector chi_square(model, scenario.noise_std, options.chi_square);
  const bool record = options.record_trajectory;

  Recorder recorder(M, Q, record ? static_cast<std::size_t>(steps) : 0);
  DetectorTrace& trace = recorder.result().trace;
  if (options.record_detector_trace) {
    trace.theta_hat_norm.reserve(static_cast<std::size_t>(steps));
    trace.chi_square.reserve(static_cast<std::size_t>(steps));
    trace.chi_square_threshold = chi_square.threshold();
  }
  SimulationMetrics metrics;
  metrics.rmse_theta.assign(Q, 0.0);
  double sum_d2 = 0, sum_psi2 = 0;
  std::vector<double> sum_theta2(Q, 0.0);
  Clock::duration runtime_time{};

  Eigen::VectorXd x = scenario.initial_state;
  const bool oracle = scenario.attack_update == models::AttackUpdate::kOracle;
  const models::PrintedAttackUpdate printed_update(model, matrices);
  // The true w of (9) (noise-free), tracked for the oracle mode only: at rest, w_0 = C x_0 + Phi theta_0.
  Eigen::VectorXd w_true = model.C * x + model.Phi * scenario.attack_at(0.0);
  const auto loop_start = Clock::now();
  int step = 0;
  for (; step < steps; ++step) {
    const double t = step * dt;
    Eigen::VectorXd theta = scenario.attack_at(t);
    const Eigen::VectorXd cx = model.C * x;
    Eigen::VectorXd y = cx + model.Phi * theta;  // (8)
    disturbances.add_measurement_noise(y);
    replay.apply(t, cx, y, theta);
    if (disturbances.dropped(step)) y.setConstant(std::numeric_limits<double>::quiet_NaN());
    std::array<double, M> measurement{};
    for (int i = 0; i < M; ++i) measurement[i] = y(i);

    if (step == 0) {
      std::array<double, kStates> prior{};
      for (int i = 0; i < kStates; ++i) prior[i] = scenario.initial_prior(i);
      if (observer.initialize(measurement, prior) != runtime::StepStatus::kOk) {
        throw common::NumericalError("observer initialization rejected the first measurement");
      }
      if (!scenario.initial_estimate_error.isZero(0)) {
        // Unknown start: x^_0 off by the declared error, w^_0 = C x^_0 as initialize() keeps it.
        std::array<double, kStates> start = observer.state_estimate();
        for (int i = 0; i < kStates; ++i) start[i] += scenario.initial_estimate_error(i);
        const Eigen::VectorXd c_start = model.C * to_eigen(start);
        std::array<double, M> w_hat{};
        for (int i = 0; i < M; ++i) w_hat[i] = c_start(i);
        if (observer.set_state(start, observer.filter_state(), w_hat, observer.attack_estimate()) !=
            runtime::StepStatus::kOk) {
          throw common::NumericalError("the initial estimate error made the estimate non-finite");
        }
      }
      chi_square.initialize(to_eigen(observer.state_estimate()));
    }

    const auto runtime_start = Clock::now();
    std::array<double, kStates> feedback{};
    if (scenario.feedback == models::Feedback::kObserver) {
      feedback = observer.state_estimate();
    } else {
      const Eigen::VectorXd from_measurement = x + state_map * (y - model.C * x);
      for (int i = 0; i < kStates; ++i) feedback[i] = from_measurement(i);
    }
    runtime::PathProjection<double> projected;
    runtime::Command<double> command;
    const runtime::StepStatus follow_status = follower.step(feedback, command, projected);
    const std::array<double, 2> input{command.v, command.delta};
    const auto& theta_hat = observer.attack_estimate();
    const bool alarm_raised = alarm.update(theta_hat);
    runtime_time += Clock::now() - runtime_start;

    runtime::PathProjection<double> true_projection;
    true_tracker.reset();
    if (true_tracker.project(x(0), x(1), x(2), true_projection) != runtime::StepStatus::kOk) {
      throw common::NumericalError("the true state left the finite range at t = " + std::to_string(t));
    }
    const auto& x_hat = observer.state_estimate();

    if (record) {
      recorder.push(t);
      for (int i = 0; i < kStates; ++i) recorder.push(x(i));
      for (int i = 0; i < M; ++i) recorder.push(y(i));
      for (int i = 0; i < kStates; ++i) recorder.push(x_hat[i]);
      for (int i = 0; i < M; ++i) recorder.push(observer.filter_state()[i]);
      for (int i = 0; i < M; ++i) recorder.push(observer.filter_estimate()[i]);
      for (int i = 0; i < Q; ++i) recorder.push(theta(i));
      for (int i = 0; i < Q; ++i) recorder.push(theta_hat[i]);
      recorder.push(true_projection.d);
      recorder.push(true_projection.psi);
      recorder.push(projected.d);
      recorder.push(projected.psi);
      recorder.push(input[0]);
      recorder.push(input[1]);
      recorder.push(alarm_raised ? 1.0 : 0.0);
      recorder.end_row();
    }

    sum_d2 += true_projection.d * true_projection.d;
    sum_psi2 += true_projection.psi * true_projection.psi;
    for (int i = 0; i < Q; ++i) sum_theta2[i] += (theta(i) - theta_hat[i]) * (theta(i) - theta_hat[i]);
    if (t >= onset) {
      metrics.max_abs_d_after_onset = std::max(metrics.max_abs_d_after_onset, std::abs(true_projection.d));
      if (alarm_raised && !metrics.alarm_delay_s) metrics.alarm_delay_s = t - onset;
    } else if (alarm_raised) {
      ++metrics.false_alarm_steps;
      if (!metrics.first_false_alarm_s) metrics.first_false_alarm_s = t;
    }
    const Eigen::Vector2d applied(input[0], input[1]);
    const Eigen::Vector2d odometry = disturbances.measured_input(applied);
    const double chi_square_statistic =
        options.run_chi_square ? chi_square.step(y, odometry) : std::numeric_limits<double>::quiet_NaN();
    if (chi_square_statistic > chi_square.threshold()) {
      if (t >= onset) {
        if (!metrics.chi_square_delay_s) metrics.chi_square_delay_s = t - onset;
      } else if (!metrics.chi_square_first_false_alarm_s) {
        metrics.chi_square_first_false_alarm_s = t;
      }
    }
    if (options.record_detector_trace) {
      double norm2 = 0;
      for (int i = 0; i < Q; ++i) norm2 += theta_hat[i] * theta_hat[i];
      trace.theta_hat_norm.push_back(std::sqrt(norm2));
      trace.chi_square.push_back(chi_square_statistic);
    }

    // The printed (22) needs z^_k and theta^_k from before the step; only the oracle mode pays for them.
    Eigen::VectorXd z_hat, theta_hat_before;
    if (oracle) {
      z_hat = augmented(observer.state_estimate(), observer.filter_estimate());
      theta_hat_before = to_eigen(theta_hat);
    }
    const auto observer_start = Clock::now();
    // Odometry error: the observer is told the measured inputs; the plant moves with the applied ones.
    const runtime::StepStatus status = observer.step(measurement, {odometry(0), odometry(1)});
    runtime_time += Clock::now() - observer_start;
    if (status == runtime::StepStatus::kMeasurementNotFinite) ++metrics.measurement_rejected_steps;
    else if (status != runtime::StepStatus::kOk) {
      throw common::NumericalError("observer step failed at t = " + std::to_string(t));
    }
    if (follow_status == runtime::StepStatus::kPathEnd) {
      metrics.path_end_reached = true;
      ++step;
      break;
    }
    const Eigen::Vector2d& u = applied;
    const Eigen::VectorXd x_next =
        models::plant_step(model, scenario.integration, scenario.rk4_substeps, scenario.plant_wheelbase, x, u);
    if (oracle) {
      const Eigen::VectorXd w_true_next = printed_update.next_filter_state(w_true, x, theta);
      // Printed (22): replace the realizable theta^_{k+1} by the one computed from the truth.
      const Eigen::VectorXd theta_next = printed_update.next(
          theta_hat_before, augmented(x, w_true), z_hat, augmented(x_next, w_true_next),
          augmented(observer.state_estimate(), observer.filter_estimate()), u);
      std::array<double, Q> theta_override{};
      for (int i = 0; i < Q; ++i) theta_override[i] = theta_next(i);
      if (observer.set_state(observer.state_estimate(), observer.filter_state(), observer.filter_estimate(),
                             theta_override) != runtime::StepStatus::kOk) {
        throw common::NumericalError("printed (22) gave a non-finite attack estimate at t = " + std::to_string(t));
      }
      w_true = w_true_next;
    }
    x = x_next;
  }
  metrics.sim_wall_s = std::chrono::duration<double>(Clock::now() - loop_start).count();
  metrics.steps = step;
  metrics.mean_step_ns = std::chrono::duration<double, std::nano>(runtime_time).count() / step;
  metrics.rmse_d = root_mean_square(sum_d2, step);
  metrics.rmse_psi = root_mean_square(sum_psi2, step);
  for (int i = 0; i < Q; ++i) metrics.rmse_theta[i] = root_mean_square(sum_theta2[i], step);
  // Overflowing inputs (an attack of 1e308 m, a start at 1e300 m) must not end as a silent null.
  bool finite = std::isfinite(metrics.rmse_d) && std::isfinite(metrics.rmse_psi) &&
                std::isfinite(metrics.max_abs_d_after_onset);
  for (double value : metrics.rmse_theta) finite = finite && std::isfinite(value);
  if (!finite) {
    throw common::NumericalError("the run's metrics are not finite (overflow): check the scenario's "
                                 "initial_state and attack amplitudes");
  }

  SimulationResult& result = recorder.result();
  result.metrics = metrics;
  for (const auto& waypoint : scenario.path.waypoints) {
    if (!record) break;
    result.path_x.push_back(waypoint.x());
    result.path_y.push_back(waypoint.y());
  }
  return std::move(result);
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
