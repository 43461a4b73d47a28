// The firmware's main loop: SysTick every dt of the gains; each interrupt wakes the loop, which
// reads the pose sensors and the wheel odometry of the interval since the previous tick, runs one
// spoofguard tick and writes the actuators. The sensors and actuators are volatile globals
// standing in for a board's drivers.
#include <cstdint>

#include "car_like_heading_gains.hpp"
#include "firmware_loop.h"

namespace {
constexpr std::uint32_t kCoreClockHz = 168000000u;  // STM32F4 at full speed
constexpr std::uint32_t kTicksPerStep =
    static_cast<std::uint32_t>(static_cast<double>(kCoreClockHz) * spoofguard::gains::car_like_heading::kGains<double>.dt);
static_assert(kTicksPerStep >= 1 && kTicksPerStep <= 0x1000000u, "SysTick reload is 24 bits");

volatile std::uint32_t& reg(std::uintptr_t address) { return *reinterpret_cast<volatile std::uint32_t*>(address); }
}  // namespace

volatile float g_sensor_pose[SPOOFGUARD_OUTPUTS];  // written by the sensor drivers
volatile float g_odometry[2];                      // wheel speed, steering angle over the last interval
volatile float g_actuator_command[2];              // read by the motor and steering drivers
volatile std::uint8_t g_status[3];                 // follower, observer, alarm of the last tick
volatile std::uint32_t g_systicks;
volatile std::uint32_t g_overruns;                 // ticks missed because a step took longer than dt

extern "C" void SysTick_Handler(void) { g_systicks = g_systicks + 1; }

int main() {
  float y[SPOOFGUARD_OUTPUTS];
  for (int i = 0; i < SPOOFGUARD_OUTPUTS; ++i) y[i] = g_sensor_pose[i];
  const float prior[3] = {y[0], y[1], y[2]};
  if (spoofguard_start(y, prior) != 0) {
    for (;;) {
    }
  }
  reg(0xE000E014u) = kTicksPerStep - 1u;  // SYST_RVR
  reg(0xE000E018u) = 0u;                  // SYST_CVR
  reg(0xE000E010u) = 7u;                  // SYST_CSR: processor clock, interrupt, enable
  std::uint32_t seen = g_systicks;
  for (;;) {
    while (g_systicks == seen) __asm volatile("wfi");
    const std::uint32_t now = g_systicks;
    g_overruns = g_overruns + (now - seen - 1u);
    seen = now;
    for (int i = 0; i < SPOOFGUARD_OUTPUTS; ++i) y[i] = g_sensor_pose[i];
    const float odometry[2] = {g_odometry[0], g_odometry[1]};
    const spoofguard_tick_result result = spoofguard_tick(y, odometry);
    g_actuator_command[0] = result.v;
    g_actuator_command[1] = result.delta;
    g_status[0] = result.follower_status;
    g_status[1] = result.observer_status;
    g_status[2] = result.alarm;
  }
}
