/* The C API driven from C99 (built with -std=c99 -Wall -Wextra -Werror -pedantic): what a C
   firmware's control task does, with the measurements and odometry given as arrays. */
#include "c_api_client.h"

int c_api_client_run(const float* path_xy, size_t waypoint_count, int closed, const float* y0,
                     const float prior_pose[3], const float* measurements, const float* odometry,
                     size_t steps, c_api_client_step* out) {
  const spoofguard_sizes sizes = spoofguard_get_sizes();
  size_t k;
  if (sizes.states > C_API_CLIENT_MAX_SIZE || sizes.outputs > C_API_CLIENT_MAX_SIZE ||
      sizes.attacks > C_API_CLIENT_MAX_SIZE) {
    return 1;
  }
  if (spoofguard_set_path(path_xy, waypoint_count, closed) != SPOOFGUARD_OK) return 2;
  if (spoofguard_start(y0, sizes.outputs, prior_pose) != SPOOFGUARD_OK) return 3;
  for (k = 0; k < steps; ++k) {
    c_api_client_step* step = &out[k];
    const float* y = &measurements[k * sizes.outputs];
    step->tick = spoofguard_tick(y, sizes.outputs, odometry == NULL ? NULL : &odometry[2 * k]);
    step->estimate_status = spoofguard_estimate(step->estimate, sizes.states);
    step->attack_status = spoofguard_attack_estimate(step->attack_estimate, sizes.attacks);
    step->alarm = spoofguard_alarm();
  }
  return 0;
}
