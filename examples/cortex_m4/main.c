/* The firmware's main loop, in C99 against spoofguard's C API: SysTick every dt of the gains; each
   interrupt wakes the loop, which reads the pose sensors and the wheel odometry of the interval
   since the previous tick, runs one spoofguard tick and writes the actuators. The sensors and
   actuators are volatile globals standing in for a board's drivers. */
#include <stddef.h>
#include <stdint.h>

#include "spoofguard/runtime/c_api.h"

/* STM32F4 at full speed. startup.c does not set the clock up (no PLL, flash wait states or ART
   accelerator): a board's clock code must bring the core to this frequency before main, or the
   SysTick below fires every 10.5 dt at the 16 MHz reset clock (docs/firmware.md). */
#define CORE_CLOCK_HZ 168000000.0f
#define OUTPUTS 3                  /* the heading model measures x, y and the heading */

/* A 60 m x 30 m rectangular track with cut corners, counter-clockwise [m]. */
static const float kWaypoints[] = {0, 0, 50, 0, 60, 5, 60, 25, 50, 30, 10, 30, 0, 25, -5, 15, 0, 5};

volatile float g_sensor_pose[OUTPUTS]; /* written by the sensor drivers */
volatile float g_odometry[2];          /* wheel speed, steering angle over the last interval */
volatile float g_actuator_command[2];  /* read by the motor and steering drivers */
volatile uint8_t g_status[3];          /* follower, observer, alarm of the last tick */
volatile uint32_t g_systicks;
volatile uint32_t g_overruns; /* ticks missed because a step took longer than dt */

void SysTick_Handler(void) { g_systicks = g_systicks + 1u; }

static volatile uint32_t* reg(uintptr_t address) { return (volatile uint32_t*)address; }

static void halt(void) {
  for (;;) {
  }
}

int main(void) {
  const spoofguard_sizes sizes = spoofguard_get_sizes();
  const uint32_t ticks_per_step = (uint32_t)(CORE_CLOCK_HZ * spoofguard_dt());
  float y[OUTPUTS];
  float prior[3];
  uint32_t seen;
  int i;
  if (sizes.outputs != OUTPUTS || ticks_per_step < 1u || ticks_per_step > 0x1000000u) halt(); /* SysTick: 24 bits */
  if (spoofguard_set_path(kWaypoints, sizeof kWaypoints / sizeof kWaypoints[0] / 2, 1) != SPOOFGUARD_OK) halt();
  for (i = 0; i < OUTPUTS; ++i) y[i] = g_sensor_pose[i];
  prior[0] = y[0];
  prior[1] = y[1];
  prior[2] = y[2];
  if (spoofguard_start(y, OUTPUTS, prior) != SPOOFGUARD_OK) halt();
  *reg(0xE000E014u) = ticks_per_step - 1u; /* SYST_RVR */
  *reg(0xE000E018u) = 0u;                  /* SYST_CVR */
  *reg(0xE000E010u) = 7u;                  /* SYST_CSR: processor clock, interrupt, enable */
  seen = g_systicks;
  for (;;) {
    uint32_t now;
    float odometry[2];
    spoofguard_tick_result result;
    while (g_systicks == seen) __asm__ __volatile__("wfi");
    now = g_systicks;
    g_overruns = g_overruns + (now - seen - 1u);
    seen = now;
    for (i = 0; i < OUTPUTS; ++i) y[i] = g_sensor_pose[i];
    odometry[0] = g_odometry[0];
    odometry[1] = g_odometry[1];
    result = spoofguard_tick(y, OUTPUTS, odometry);
    g_actuator_command[0] = result.v;
    g_actuator_command[1] = result.delta;
    g_status[0] = result.follower;
    g_status[1] = result.observer;
    g_status[2] = result.alarm;
  }
}
