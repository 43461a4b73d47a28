// Replays a spoofguard-sim scenario run (observer feedback) with the runtime compiled for
// SPOOFGUARD_REPLAY_SCALAR (float or double), on whatever CPU this is built for: the plant (4)-(6)
// and the attack theta_k are replayed in double from the run's trajectory.csv, the control loop
// (observer + follower + alarm) runs in the chosen scalar, exactly as firmware would
// (docs/firmware.md, "Float on a real ARM instruction set"): every tick is the odometry tick
// tick(y_k, odometry over [k-1, k]), the call sequence the simulator's numbers are those of, with the
// wheels reporting the command applied over that interval (the replayed scenarios have no odometry
// error).
//
//   scenario_replay TRAJECTORY.csv PATH.csv open|closed OUT.csv
//
// From TRAJECTORY.csv it takes the initial plant state, the initial estimate, theta_k and the
// measurement noise of each row (y_k - C x_k - Phi theta_k of the recorded run); PATH.csv is the
// run's waypoints, open or closed as the scenario's path file says. OUT.csv has one row per step: t, x, y, phi, x_hat, y_hat, phi_hat, theta_hat*,
// d (true distance to the path), d_fb, v, delta, alarm. Exit 0 written, 2 bad input (one line).
// Built with -fno-exceptions: every failure is reported and returned, never thrown.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include SPOOFGUARD_REPLAY_GAINS_HEADER
#include "spoofguard/runtime/runtime.hpp"

namespace rt = spoofguard::runtime;
namespace vehicle = SPOOFGUARD_REPLAY_GAINS_NAMESPACE;
using Scalar = SPOOFGUARD_REPLAY_SCALAR;

namespace {

constexpr int N = vehicle::kStates;
constexpr int M = vehicle::kOutputs;
constexpr int Q = vehicle::kAttacks;
constexpr std::size_t kPathCapacity = 4096;

struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  int column(const char* name) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

int fail(const std::string& message) {
  std::fprintf(stderr, "scenario_replay: %s\n", message.c_str());
  return 2;
}

// A CSV of numbers with a header row; false (and a message) on anything else.
bool read_csv(const char* file, Table& table, std::string& error) {
  std::FILE* in = std::fopen(file, "r");
  if (!in) {
    error = std::string(file) + ": cannot open";
    return false;
  }
  std::string line;
  bool header = true;
  int c;
  auto flush = [&]() -> bool {
    if (line.empty()) return true;
    std::vector<std::string> cells;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (header) {
      table.names = cells;
      header = false;
    } else {
      if (cells.size() != table.names.size()) {
        error = std::string(file) + ": row " + std::to_string(table.rows.size() + 1) + ": expected " +
                std::to_string(table.names.size()) + " cells, got " + std::to_string(cells.size());
        return false;
      }
      std::vector<double> row;
      for (const std::string& cell : cells) {
        char* end = nullptr;
        const double value = std::strtod(cell.c_str(), &end);
        if (end == cell.c_str() || *end != '\0') {
          error = std::string(file) + ": row " + std::to_string(table.rows.size() + 1) + ": expected a number, got \"" +
                  cell + "\"";
          return false;
        }
        row.push_back(value);
      }
      table.rows.push_back(std::move(row));
    }
    line.clear();
    return true;
  };
  bool ok = true;
  while (ok && (c = std::fgetc(in)) != EOF) {
    if (c == '\n') ok = flush();
    else if (c != '\r') line += static_cast<char>(c);
  }
  if (ok) ok = flush();
  std::fclose(in);
  if (ok && (table.names.empty() || table.rows.empty())) {
    error = std::string(file) + ": expected a header and at least one row";
    ok = false;
  }
  return ok;
}

/// The columns of docs/simulation.md the replay reads.
struct Columns {
  int x[N], x_hat[N], y[M], theta[Q], waypoint_x, waypoint_y;
};

bool find_columns(const Table& run, const Table& waypoints, const char* run_file, const char* path_file, Columns& c,
                  std::string& error) {
  auto need = [&](const Table& table, const std::string& name, const char* file, int& index) {
    index = table.column(name.c_str());
    if (index < 0) error = std::string(file) + ": no column " + name;
    return index >= 0;
  };
  const char* state_names[3] = {"x", "y", "phi"};
  const char* estimate_names[3] = {"x_hat", "y_hat", "phi_hat"};
  for (int i = 0; i < N; ++i) {
    if (!need(run, state_names[i], run_file, c.x[i]) || !need(run, estimate_names[i], run_file, c.x_hat[i])) return false;
  }
  for (int i = 0; i < M; ++i) {
    if (!need(run, "y" + std::to_string(i + 1), run_file, c.y[i])) return false;
  }
  for (int i = 0; i < Q; ++i) {
    if (!need(run, "theta" + std::to_string(i + 1), run_file, c.theta[i])) return false;
  }
  return need(waypoints, "x", path_file, c.waypoint_x) && need(waypoints, "y", path_file, c.waypoint_y);
}

/// The replay's CSV (compared by tests/firmware/compare_replay.py): header, then one row per tick.
void write_header(std::FILE* out) {
  std::fprintf(out, "t,x,y,phi,x_hat,y_hat,phi_hat");
  for (int i = 1; i <= Q; ++i) std::fprintf(out, ",theta%d_hat", i);
  std::fprintf(out, ",d,d_fb,v,delta,alarm\n");
}

void write_row(std::FILE* out, double t, const rt::Vector<double, N>& x, const rt::Vector<Scalar, N>& x_hat,
               const rt::Vector<Scalar, Q>& theta_hat, double true_d, const rt::TickResult<Scalar>& tick) {
  std::fprintf(out, "%.17g,%.17g,%.17g,%.17g", t, x[0], x[1], x[2]);
  for (int i = 0; i < N; ++i) std::fprintf(out, ",%.17g", static_cast<double>(x_hat[static_cast<std::size_t>(i)]));
  for (int i = 0; i < Q; ++i) std::fprintf(out, ",%.17g", static_cast<double>(theta_hat[static_cast<std::size_t>(i)]));
  std::fprintf(out, ",%.17g,%.17g,%.17g,%.17g,%d\n", true_d, static_cast<double>(tick.projection.d),
               static_cast<double>(tick.command.v), static_cast<double>(tick.command.delta), tick.alarm ? 1 : 0);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5 || (std::strcmp(argv[3], "open") != 0 && std::strcmp(argv[3], "closed") != 0)) {
    return fail("usage: scenario_replay TRAJECTORY.csv PATH.csv open|closed OUT.csv");
  }
  const bool closed = std::strcmp(argv[3], "closed") == 0;
  const char* out_file = argv[4];
  Table run, waypoints;
  std::string error;
  if (!read_csv(argv[1], run, error) || !read_csv(argv[2], waypoints, error)) return fail(error);

  Columns c;
  if (!find_columns(run, waypoints, argv[1], argv[2], c, error)) return fail(error);

  const auto& plant_gains = vehicle::kGains<double>;   // the world: double
  const auto& gains = vehicle::kGains<Scalar>;         // the firmware: Scalar
  auto path = std::make_unique<rt::Path<Scalar, kPathCapacity>>(closed);
  auto true_path = std::make_unique<rt::Path<double, kPathCapacity>>(closed);
  for (const auto& row : waypoints.rows) {
    if (!path->push_back(static_cast<Scalar>(row[c.waypoint_x]), static_cast<Scalar>(row[c.waypoint_y])) ||
        !true_path->push_back(row[c.waypoint_x], row[c.waypoint_y])) {
      return fail(std::string(argv[2]) + ": expected at most " + std::to_string(kPathCapacity) + " finite waypoints");
    }
  }
  rt::ControlLoop<Scalar, N, M, Q, kPathCapacity> loop(gains, *path);
  rt::PathTracker<double, kPathCapacity> true_tracker(*true_path);
  const rt::CarLikeDynamics<double> plant(plant_gains.dt, plant_gains.vehicle.wheelbase);

  // The recorded measurement minus its noise-free part: the noise of the run, replayed as is.
  auto noise_free = [&](const rt::Vector<double, N>& x, const std::vector<double>& row) {
    rt::Vector<double, M> y{};
    for (int i = 0; i < M; ++i) {
      double acc = 0;
      for (int j = 0; j < N; ++j) acc += plant_gains.C[i][j] * x[static_cast<std::size_t>(j)];
      for (int j = 0; j < Q; ++j) acc += plant_gains.Phi[i][j] * row[static_cast<std::size_t>(c.theta[j])];
      y[static_cast<std::size_t>(i)] = acc;
    }
    return y;
  };

  const std::vector<double>& first = run.rows.front();
  rt::Vector<double, N> x{};
  rt::Vector<Scalar, N> x_hat0{};
  rt::Vector<Scalar, M> w0{}, w_hat0{};
  for (int i = 0; i < N; ++i) {
    x[static_cast<std::size_t>(i)] = first[static_cast<std::size_t>(c.x[i])];
    x_hat0[static_cast<std::size_t>(i)] = static_cast<Scalar>(first[static_cast<std::size_t>(c.x_hat[i])]);
  }
  // Observer::initialize leaves w_0 = y_0, w^_0 = C x^_0, theta^_0 = 0: the same state, from the
  // run's own initial estimate (its prior is a scenario key, not a trajectory column).
  for (int i = 0; i < M; ++i) {
    w0[static_cast<std::size_t>(i)] = static_cast<Scalar>(first[static_cast<std::size_t>(c.y[i])]);
    Scalar acc = Scalar(0);
    for (int j = 0; j < N; ++j) acc += gains.C[i][j] * x_hat0[static_cast<std::size_t>(j)];
    w_hat0[static_cast<std::size_t>(i)] = acc;
  }
  if (loop.observer().set_state(x_hat0, w0, w_hat0, {}) != rt::StepStatus::kOk) {
    return fail(std::string(argv[1]) + ": the initial estimate is not finite");
  }

  std::FILE* out = std::fopen(out_file, "w");
  if (!out) return fail(std::string(out_file) + ": cannot write");
  write_header(out);

  const int t_column = run.column("t");
  rt::Vector<Scalar, 2> odometry{};  // over the interval that just elapsed; none before the first tick
  for (std::size_t k = 0; k < run.rows.size(); ++k) {
    const std::vector<double>& row = run.rows[k];
    const rt::Vector<double, M> clean = noise_free(x, row);
    const rt::Vector<double, M> recorded_clean =
        noise_free(rt::Vector<double, N>{row[static_cast<std::size_t>(c.x[0])], row[static_cast<std::size_t>(c.x[1])],
                                         row[static_cast<std::size_t>(c.x[2])]},
                   row);
    rt::Vector<Scalar, M> y{};
    for (int i = 0; i < M; ++i) {
      const double noise = row[static_cast<std::size_t>(c.y[i])] - recorded_clean[static_cast<std::size_t>(i)];
      y[static_cast<std::size_t>(i)] = static_cast<Scalar>(clean[static_cast<std::size_t>(i)] + noise);
    }
    // The deferred observer step over [k-1, k] with y_{k-1} and the odometry, then the decision on x^_k.
    const rt::TickResult<Scalar> tick = loop.tick(y, odometry);
    const rt::Vector<Scalar, N> x_hat = loop.observer().state_estimate();
    const auto theta_hat = loop.observer().attack_estimate();
    if (!rt::observer_stepped(tick.observer)) {
      std::fclose(out);
      return fail("the observer failed at row " + std::to_string(k + 1) + ": " + rt::to_string(tick.observer));
    }
    rt::PathProjection<double> truth;
    true_tracker.reset();
    if (true_tracker.project(x[0], x[1], x[2], truth) != rt::StepStatus::kOk) {
      std::fclose(out);
      return fail("the plant left the finite range at row " + std::to_string(k + 1));
    }
    write_row(out, row[static_cast<std::size_t>(t_column)], x, x_hat, theta_hat, truth.d, tick);
    if (tick.follower == rt::StepStatus::kPathEnd) break;
    x = plant.step(x, {static_cast<double>(tick.command.v), static_cast<double>(tick.command.delta)});
    odometry = {tick.command.v, tick.command.delta};
  }
  if (std::fclose(out) != 0) return fail(std::string(out_file) + ": write failed");
  return 0;
}
