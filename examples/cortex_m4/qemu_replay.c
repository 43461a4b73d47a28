/* The Cortex-M4F image replaying a spoofguard-sim run on an emulated board (qemu-system-arm
   -M netduinoplus2, an STM32F405), docs/firmware.md "The image on an emulated Cortex-M4F". C99 on
   spoofguard's C API, built as the firmware is (arm-none-eabi.cmake, startup.c, stm32f4.ld,
   newlib-nano and its libm, spoofguard_c_api.cpp on the float gains certified for float): only
   main differs. Instead of SysTick, sensors and actuators, it reads a scenario's measurements from
   a host file and writes the loop's outputs back (semihosting). The plant (4)-(6), the attack and
   the true path error are the world, in double (qemu_replay_world.h), outside the tick; every
   tick is the odometry tick, the wheels reporting the command over the elapsed interval.

   Input (replay.in, little-endian, written by tests/firmware/semihosted_replay.py pack):
     int32 magic 'SGR1', states, outputs, attacks, waypoints, closed (0/1), rows, truth (0/1)
     waypoints x (x, y) double; x_0 (states) and x^_0 (states) double
     rows x (t, recorded x (states), recorded y (outputs), theta (attacks)) double
   The measurement is the world's C x + Phi theta plus the run's noise, y - C x - Phi theta of the
   recorded row (as examples/scenario_replay). truth 0 skips the true path error (d = NaN): its
   global projection in soft-float double is most of the emulated instructions, and an instruction
   trace needs only the ticks.
   Output (replay.out), one record per row until the input or the path ends: t, x, x^, theta^, d,
   d_fb, v, delta (double), then alarm, observer status, follower status and the tick's SysTick
   count (uint32). SysTick runs on the processor clock around spoofguard_tick only: under -icount
   the count is the instructions the tick executed (semihosted_replay.py unpack converts it).
   Exit status (semihosting): 0 written, 2 bad input, 3 the loop failed. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "qemu_replay_world.h"
#include "semihosting.h"
#include "spoofguard/runtime/c_api.h"

enum { MAX_OUTPUTS = 8, MAX_ATTACKS = 8, MAX_WAYPOINTS = 512, MAGIC = 0x31524753 /* "SGR1" */ };
enum { STATES = REPLAY_WORLD_STATES, MAX_RECORD = 5 + 2 * STATES + MAX_ATTACKS };

typedef struct {
  int32_t magic, states, outputs, attacks, waypoints, closed, rows, truth;
} input_header;

static float g_path_xy[2 * MAX_WAYPOINTS];
static double g_true_path_xy[2 * MAX_WAYPOINTS];

static void stop(const char* message, int32_t status) {
  semihosting_write_text(message);
  semihosting_exit(status);
}

/* SYST_CVR, not inlined: tests/firmware/count_instructions.py counts a tick's instructions by
   trace from one read in this function to the next. */
__attribute__((noinline)) uint32_t spoofguard_replay_systick_now(void) {
  return *(volatile uint32_t*)0xE000E018u;
}

/* SysTick free-running down from 2^24 - 1 on the processor clock, no interrupt. */
static void start_systick(void) {
  *(volatile uint32_t*)0xE000E014u = 0x00FFFFFFu; /* SYST_RVR */
  *(volatile uint32_t*)0xE000E018u = 0u;          /* SYST_CVR */
  *(volatile uint32_t*)0xE000E010u = 5u;          /* SYST_CSR: processor clock, enable */
}

/* startup.c's vector table names it; the replay enables no SysTick interrupt. */
void SysTick_Handler(void) {}

static void read_header(int32_t in, input_header* header) {
  const spoofguard_sizes sizes = spoofguard_get_sizes();
  if (!semihosting_read_all(in, header, sizeof *header) || header->magic != MAGIC) {
    stop("qemu_replay: replay.in: not a replay input\n", 2);
  }
  if (header->states != STATES || (size_t)header->states != sizes.states ||
      (size_t)header->outputs != sizes.outputs || (size_t)header->attacks != sizes.attacks ||
      header->outputs > MAX_OUTPUTS || header->attacks > MAX_ATTACKS || header->rows < 1 ||
      header->waypoints < 2 || header->waypoints > MAX_WAYPOINTS) {
    stop("qemu_replay: replay.in: sizes differ from the image's gains or its path capacity\n", 2);
  }
}

static void read_path(int32_t in, const input_header* header) {
  int32_t i;
  if (!semihosting_read_all(in, g_true_path_xy, (size_t)header->waypoints * 2 * sizeof(double))) {
    stop("qemu_replay: replay.in: input ends in the path\n", 2);
  }
  for (i = 0; i < 2 * header->waypoints; ++i) g_path_xy[i] = (float)g_true_path_xy[i];
  if (spoofguard_set_path(g_path_xy, (size_t)header->waypoints, header->closed) != SPOOFGUARD_OK ||
      (header->truth && !replay_world_set_path(g_true_path_xy, (size_t)header->waypoints, header->closed))) {
    stop("qemu_replay: replay.in: the path was refused\n", 2);
  }
}

/* The loop's start on the run's first estimate: with C of full row rank, start(y_0, x^_0) leaves
   x^_0 + C^+ (y_0 - C x^_0) = x^_0 (the run's prior is a scenario key, not a trajectory column). */
static void start_loop(const double* x_hat0, const double* first_y, int32_t outputs) {
  float y0[MAX_OUTPUTS];
  float prior[STATES];
  int32_t i;
  for (i = 0; i < outputs; ++i) y0[i] = (float)first_y[i];
  for (i = 0; i < STATES; ++i) prior[i] = (float)x_hat0[i];
  if (spoofguard_start(y0, (size_t)outputs, prior) != SPOOFGUARD_OK) stop("qemu_replay: the start was refused\n", 3);
}

/* One replayed row: the measurement of the true state x with the run's noise, the timed odometry
   tick, the record, the plant over [k, k+1]. Returns 0 at the path's end. */
static int replay_row(const input_header* header, const double* row, double x[STATES], float odometry[2],
                      int32_t out) {
  const double* recorded_x = row + 1;
  const double* recorded_y = row + 1 + STATES;
  const double* theta = row + 1 + STATES + header->outputs;
  double recorded_clean[MAX_OUTPUTS], clean[MAX_OUTPUTS], record[MAX_RECORD];
  float y[MAX_OUTPUTS], x_hat[STATES], theta_hat[MAX_ATTACKS];
  uint32_t flags[4], before, after;
  spoofguard_tick_result tick;
  int32_t i, n = 0;
  replay_world_measure(recorded_x, theta, recorded_clean);
  replay_world_measure(x, theta, clean);
  for (i = 0; i < header->outputs; ++i) y[i] = (float)(clean[i] + (recorded_y[i] - recorded_clean[i]));
  before = spoofguard_replay_systick_now();
  tick = spoofguard_tick(y, (size_t)header->outputs, odometry);
  after = spoofguard_replay_systick_now();
  if (tick.observer != SPOOFGUARD_OK && tick.observer != SPOOFGUARD_MEASUREMENT_PARTIAL &&
      tick.observer != SPOOFGUARD_MEASUREMENT_NOT_FINITE) {
    stop("qemu_replay: the observer failed\n", 3);
  }
  if (spoofguard_estimate(x_hat, STATES) != SPOOFGUARD_OK ||
      spoofguard_attack_estimate(theta_hat, (size_t)header->attacks) != SPOOFGUARD_OK) {
    stop("qemu_replay: no estimate after a tick\n", 3);
  }
  record[n++] = row[0];
  for (i = 0; i < STATES; ++i) record[n++] = x[i];
  for (i = 0; i < STATES; ++i) record[n++] = (double)x_hat[i];
  for (i = 0; i < header->attacks; ++i) record[n++] = (double)theta_hat[i];
  record[n] = (double)NAN;
  if (header->truth && !replay_world_path_error(x, &record[n])) stop("qemu_replay: the plant left the finite range\n", 3);
  ++n;
  record[n++] = (double)tick.d;
  record[n++] = (double)tick.v;
  record[n++] = (double)tick.delta;
  flags[0] = tick.alarm;
  flags[1] = tick.observer;
  flags[2] = tick.follower;
  flags[3] = (before - after) & 0x00FFFFFFu;
  if (!semihosting_write_all(out, record, (size_t)n * sizeof(double)) || !semihosting_write_all(out, flags, sizeof flags)) {
    stop("qemu_replay: replay.out: write failed\n", 2);
  }
  replay_world_step(x, (double)tick.v, (double)tick.delta);
  odometry[0] = tick.v; /* the wheels report the command applied over [k, k+1] */
  odometry[1] = tick.delta;
  return tick.follower != SPOOFGUARD_PATH_END;
}

int main(void) {
  const int32_t in = semihosting_open("replay.in", SEMIHOSTING_READ_BINARY);
  const int32_t out = semihosting_open("replay.out", SEMIHOSTING_WRITE_BINARY);
  input_header header;
  double initial[2 * STATES];
  double row[1 + STATES + MAX_OUTPUTS + MAX_ATTACKS];
  double x[STATES];
  float odometry[2] = {0.0f, 0.0f}; /* none before the first tick, which only decides */
  size_t row_bytes;
  int32_t k, i;
  if (in < 0 || out < 0) stop("qemu_replay: cannot open replay.in or replay.out\n", 2);
  read_header(in, &header);
  read_path(in, &header);
  row_bytes = (size_t)(1 + STATES + header.outputs + header.attacks) * sizeof(double);
  if (!semihosting_read_all(in, initial, sizeof initial) || !semihosting_read_all(in, row, row_bytes)) {
    stop("qemu_replay: replay.in: input ends before the first row\n", 2);
  }
  start_loop(initial + STATES, row + 1 + STATES, header.outputs);
  for (i = 0; i < STATES; ++i) x[i] = initial[i];
  start_systick();
  for (k = 0; k < header.rows; ++k) {
    if (k > 0 && !semihosting_read_all(in, row, row_bytes)) stop("qemu_replay: replay.in: input ends early\n", 2);
    if (!replay_row(&header, row, x, odometry, out)) break;
  }
  if (!semihosting_close(out)) stop("qemu_replay: replay.out: close failed\n", 2);
  semihosting_exit(0);
  return 0;
}
