/* A C99 client of spoofguard's C API (c_api_client.c), shared with the C++ test that compares it
   with runtime::ControlLoop (c_api_test.cpp). C and C++ both include it. */
#ifndef SPOOFGUARD_TESTS_C_API_CLIENT_H
#define SPOOFGUARD_TESTS_C_API_CLIENT_H

#include <stddef.h>

#include "spoofguard/runtime/c_api.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { C_API_CLIENT_MAX_SIZE = 3 }; /* largest N, M or Q the client records */

/* What the client read back after one tick. */
typedef struct c_api_client_step {
  spoofguard_tick_result tick;
  spoofguard_status estimate_status;
  spoofguard_status attack_status;
  float estimate[C_API_CLIENT_MAX_SIZE];
  float attack_estimate[C_API_CLIENT_MAX_SIZE];
  uint8_t alarm;
} c_api_client_step;

/* Loads the path, starts from y0 and the prior pose, then ticks `steps` times with measurement k
   (measurements[k * M ...], M = spoofguard_get_sizes().outputs) and, unless odometry is NULL,
   odometry k (odometry[2 k], odometry[2 k + 1]); after each tick reads the estimate, the attack
   estimate and the alarm into out[k]. Returns 0, or the failed call: 1 sizes above
   C_API_CLIENT_MAX_SIZE, 2 set_path, 3 start. */
int c_api_client_run(const float* path_xy, size_t waypoint_count, int closed, const float* y0,
                     const float prior_pose[3], const float* measurements, const float* odometry,
                     size_t steps, c_api_client_step* out);

#ifdef __cplusplus
}
#endif

#endif
