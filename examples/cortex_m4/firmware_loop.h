/* The firmware's interface to spoofguard: a C API around runtime::ControlLoop<float, ...> with the
   gains generated for this vehicle (docs/firmware.md). No heap, no exceptions; every call returns. */
#ifndef SPOOFGUARD_EXAMPLE_FIRMWARE_LOOP_H
#define SPOOFGUARD_EXAMPLE_FIRMWARE_LOOP_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum { SPOOFGUARD_OUTPUTS = 3 }; /* the heading model measures x, y and the heading */

typedef struct {
  float v;                 /* traction speed command [m/s] */
  float delta;             /* steering angle command [rad] */
  uint8_t follower_status; /* runtime::StepStatus of the path follower (0 ok, 6 path end: stop) */
  uint8_t observer_status; /* runtime::StepStatus of the observer (0 ok, 1 measurement dropped) */
  uint8_t alarm;           /* 1 while the attack alarm is raised */
} spoofguard_tick_result;

/* Loads the path and initializes the observer from the first measurement and a prior pose
   [x, y, heading]. Returns a runtime::StepStatus (0 ok). */
uint8_t spoofguard_start(const float y0[SPOOFGUARD_OUTPUTS], const float prior[3]);

/* One control tick (every dt of the gains), called after the sensors are read: odometry is the
   wheel speed [m/s] and steering angle [rad] measured over the interval since the previous tick.
   The observer first steps over that interval with the measurement kept from the previous tick,
   then the command comes from the estimate, then the alarm; y is kept for the next tick
   (observer_status is that step's). A NaN in y marks a dropped sample. */
spoofguard_tick_result spoofguard_tick(const float y[SPOOFGUARD_OUTPUTS], const float odometry[2]);

#ifdef __cplusplus
}
#endif

#endif
