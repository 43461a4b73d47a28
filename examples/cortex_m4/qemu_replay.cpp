// The Cortex-M4F image replaying a spoofguard-sim run on an emulated board (qemu-system-arm,
// netduinoplus2: an STM32F405), docs/firmware.md "The image on an emulated Cortex-M4F". Built as
// the firmware is (arm-none-eabi.cmake, startup.c, stm32f4.ld, newlib-nano and its libm, the float
// gains certified for float); only main differs: instead of SysTick, sensors and actuators, it
// reads a scenario's measurements from a host file and writes the loop's outputs back
// (semihosting). The plant (4)-(6) and the attack run in double here, outside the step path, as
// in examples/scenario_replay; the control loop is ControlLoop<float> with the odometry tick.
//
// Input (replay.in, little-endian, written by tests/firmware/semihosted_replay.py pack):
//   int32 magic 'SGR1', states, outputs, attacks, waypoints, closed (0/1), rows, truth (0/1)
//   waypoints x (x, y) double; x_0 (states) and x^_0 (states) double
//   rows x (t, recorded x (states), recorded y (outputs), theta (attacks)) double
// Output (replay.out): one record per row (ReplayRecord), until the input ends or the path ends.
// truth 0 skips the true path error (d = NaN): the global projection of the true pose in soft-float
// double is most of the emulated instructions, and an instruction trace needs only the ticks.
// Each tick is timed with SysTick on the processor clock: under -icount the count is the
// instructions the tick executed (tests/firmware/semihosted_replay.py converts it).
// Exit status (semihosting): 0 written, 2 bad input, 3 the observer failed.
#include <cstddef>
#include <cstdint>
#include <limits>

#include "car_like_heading_gains.hpp"
#include "semihosting.h"
#include "spoofguard/runtime/control_loop.hpp"

extern "C" std::uint32_t spoofguard_replay_systick_now(void);

namespace rt = spoofguard::runtime;
namespace vehicle = spoofguard::gains::car_like_heading;

namespace {

constexpr int N = vehicle::kStates;
constexpr int M = vehicle::kOutputs;
constexpr int Q = vehicle::kAttacks;
constexpr std::size_t kPathCapacity = 512;  // the paper path at 0.5 m spacing: 433 waypoints
using Loop = rt::ControlLoop<float, N, M, Q, kPathCapacity>;

struct InputHeader {
  std::int32_t magic, states, outputs, attacks, waypoints, closed, rows, truth;
};
constexpr std::int32_t kMagic = 0x31524753;  // "SGR1"

struct InputRow {
  double t, x[N], y[M], theta[Q];
};

// One output row: what tests/firmware/compare_replay.py compares, and the tick's SysTick count.
struct ReplayRecord {
  double t, x[N], x_hat[N], theta_hat[Q], d, d_fb, v, delta;
  std::uint32_t alarm, observer_status, follower_status, tick_systick_counts;
};

rt::Path<float, kPathCapacity> g_path;
rt::Path<double, kPathCapacity> g_true_path;
Loop g_replay_loop(vehicle::kGains<float>, g_path);

volatile std::uint32_t& reg(std::uintptr_t address) { return *reinterpret_cast<volatile std::uint32_t*>(address); }
// SysTick free-running down from 2^24 - 1 on the processor clock, no interrupt.
void start_systick() {
  reg(0xE000E014u) = 0x00FFFFFFu;  // SYST_RVR
  reg(0xE000E018u) = 0u;           // SYST_CVR
  reg(0xE000E010u) = 5u;           // SYST_CSR: processor clock, enable
}

[[noreturn]] void stop(const char* message, std::int32_t status) {
  semihosting_write_text(message);
  semihosting_exit(status);
}

// y_k = C x_k + Phi theta_k (+ noise): the measurement model of the gains, in double.
void measure(const double* x, const double* theta, double* y) {
  const auto& g = vehicle::kGains<double>;
  for (int i = 0; i < M; ++i) {
    double acc = 0;
    for (int j = 0; j < N; ++j) acc += g.C[i][j] * x[j];
    for (int j = 0; j < Q; ++j) acc += g.Phi[i][j] * theta[j];
    y[i] = acc;
  }
}

void read_path(std::int32_t in, const InputHeader& header) {
  g_path.set_closed(header.closed != 0);
  g_true_path.set_closed(header.closed != 0);
  for (std::int32_t i = 0; i < header.waypoints; ++i) {
    double point[2];
    if (!semihosting_read_all(in, point, sizeof point)) stop("qemu_replay: input ends in the path\n", 2);
    if (!g_path.push_back(static_cast<float>(point[0]), static_cast<float>(point[1])) ||
        (header.truth && !g_true_path.push_back(point[0], point[1]))) {
      stop("qemu_replay: more waypoints than the path capacity, or one not finite\n", 2);
    }
  }
}

// The observer state of the run's first row: x^_0, w_0 = y_0, w^_0 = C x^_0, theta^_0 = 0, as
// Observer::initialize leaves it (the run's prior is a scenario key, not a trajectory column).
void set_initial_estimate(const double* x_hat0, const InputRow& first) {
  rt::Vector<float, N> x_hat{};
  rt::Vector<float, M> w{}, w_hat{};
  for (int i = 0; i < N; ++i) x_hat[static_cast<std::size_t>(i)] = static_cast<float>(x_hat0[i]);
  const auto& gains = vehicle::kGains<float>;
  for (int i = 0; i < M; ++i) {
    w[static_cast<std::size_t>(i)] = static_cast<float>(first.y[i]);
    float acc = 0.0f;
    for (int j = 0; j < N; ++j) acc += gains.C[i][j] * x_hat[static_cast<std::size_t>(j)];
    w_hat[static_cast<std::size_t>(i)] = acc;
  }
  if (g_replay_loop.observer().set_state(x_hat, w, w_hat, {}) != rt::StepStatus::kOk) {
    stop("qemu_replay: the initial estimate is not finite\n", 2);
  }
}

// One replayed tick: the measurement of the true state with the run's noise, the odometry tick
// (timed), the true path error. Returns false at the path's end.
bool replay_row(const InputRow& row, rt::Vector<double, N>& x, rt::Vector<float, 2>& odometry,
                rt::PathTracker<double, kPathCapacity>* true_tracker, ReplayRecord& record) {
  double recorded_clean[M], clean[M];
  measure(row.x, row.theta, recorded_clean);
  measure(x.data(), row.theta, clean);
  rt::Vector<float, M> y{};
  for (int i = 0; i < M; ++i) {
    y[static_cast<std::size_t>(i)] = static_cast<float>(clean[i] + (row.y[i] - recorded_clean[i]));
  }
  const std::uint32_t before = spoofguard_replay_systick_now();
  const rt::TickResult<float> tick = g_replay_loop.tick(y, odometry);
  const std::uint32_t after = spoofguard_replay_systick_now();
  record.tick_systick_counts = (before - after) & 0x00FFFFFFu;
  if (tick.observer != rt::StepStatus::kOk && tick.observer != rt::StepStatus::kMeasurementNotFinite) {
    stop("qemu_replay: the observer failed\n", 3);
  }
  rt::PathProjection<double> truth;
  truth.d = std::numeric_limits<double>::quiet_NaN();
  if (true_tracker) {  // a global projection, as spoofguard-sim's true path error
    true_tracker->reset();
    if (true_tracker->project(x[0], x[1], x[2], truth) != rt::StepStatus::kOk) {
      stop("qemu_replay: the plant left the finite range\n", 3);
    }
  }
  const auto& x_hat = g_replay_loop.observer().state_estimate();
  const auto& theta_hat = g_replay_loop.observer().attack_estimate();
  record.t = row.t;
  for (int i = 0; i < N; ++i) {
    record.x[i] = x[static_cast<std::size_t>(i)];
    record.x_hat[i] = static_cast<double>(x_hat[static_cast<std::size_t>(i)]);
  }
  for (int i = 0; i < Q; ++i) record.theta_hat[i] = static_cast<double>(theta_hat[static_cast<std::size_t>(i)]);
  record.d = truth.d;
  record.d_fb = static_cast<double>(tick.projection.d);
  record.v = static_cast<double>(tick.command.v);
  record.delta = static_cast<double>(tick.command.delta);
  record.alarm = tick.alarm ? 1u : 0u;
  record.observer_status = static_cast<std::uint32_t>(tick.observer);
  record.follower_status = static_cast<std::uint32_t>(tick.follower);
  const auto& g = vehicle::kGains<double>;
  const rt::CarLikeDynamics<double> plant(g.dt, g.vehicle.wheelbase);
  x = plant.step(x, {static_cast<double>(tick.command.v), static_cast<double>(tick.command.delta)});
  odometry = {tick.command.v, tick.command.delta};  // the wheels report the command over [k, k+1]
  return tick.follower != rt::StepStatus::kPathEnd;
}

}  // namespace

// The SysTick count (SYST_CVR), not inlined: the instruction count of a tick by trace
// (tests/firmware/count_instructions.py) counts from one read in this function to the next.
extern "C" __attribute__((noinline)) std::uint32_t spoofguard_replay_systick_now(void) { return reg(0xE000E018u); }

// startup.c's vector table names it; the replay enables no SysTick interrupt.
extern "C" void SysTick_Handler(void) {}

int main() {
  const std::int32_t in = semihosting_open("replay.in", SEMIHOSTING_READ_BINARY);
  const std::int32_t out = semihosting_open("replay.out", SEMIHOSTING_WRITE_BINARY);
  if (in < 0 || out < 0) stop("qemu_replay: cannot open replay.in or replay.out\n", 2);
  InputHeader header{};
  if (!semihosting_read_all(in, &header, sizeof header) || header.magic != kMagic) {
    stop("qemu_replay: replay.in: not a replay input\n", 2);
  }
  if (header.states != N || header.outputs != M || header.attacks != Q || header.rows < 1) {
    stop("qemu_replay: replay.in: sizes differ from the image's gains\n", 2);
  }
  read_path(in, header);
  double initial[2 * N];
  InputRow row{};
  if (!semihosting_read_all(in, initial, sizeof initial) || !semihosting_read_all(in, &row, sizeof row)) {
    stop("qemu_replay: replay.in: input ends before the first row\n", 2);
  }
  set_initial_estimate(initial + N, row);
  rt::Vector<double, N> x{};
  for (int i = 0; i < N; ++i) x[static_cast<std::size_t>(i)] = initial[i];
  rt::Vector<float, 2> odometry{};  // none before the first tick (the first tick only decides)
  rt::PathTracker<double, kPathCapacity> true_tracker(g_true_path);
  start_systick();
  for (std::int32_t k = 0; k < header.rows; ++k) {
    if (k > 0 && !semihosting_read_all(in, &row, sizeof row)) stop("qemu_replay: replay.in: input ends early\n", 2);
    ReplayRecord record{};
    const bool more = replay_row(row, x, odometry, header.truth ? &true_tracker : nullptr, record);
    if (!semihosting_write_all(out, &record, sizeof record)) stop("qemu_replay: replay.out: write failed\n", 2);
    if (!more) break;
  }
  if (!semihosting_close(out)) stop("qemu_replay: replay.out: close failed\n", 2);
  semihosting_exit(0);
}
