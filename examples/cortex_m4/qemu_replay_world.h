/* The world the replay image (qemu_replay.c) closes its loop through, in double: the plant (4)-(6),
   the measurement model y = C x + Phi theta and the true path error, each as spoofguard-sim
   computes it (the same runtime code in double, from the gain header's kGains<double>). Not part
   of a firmware: in a vehicle, the world is the world. */
#ifndef SPOOFGUARD_EXAMPLE_QEMU_REPLAY_WORLD_H
#define SPOOFGUARD_EXAMPLE_QEMU_REPLAY_WORLD_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

enum { REPLAY_WORLD_STATES = 3 }; /* x, y, heading */

/* The true path, waypoint_count points xy = {x0, y0, ...}: 1 when every point was taken. */
int replay_world_set_path(const double* xy, size_t waypoint_count, int closed);
/* y (outputs of the gains) = C x + Phi theta (attacks of the gains). */
void replay_world_measure(const double x[REPLAY_WORLD_STATES], const double* theta, double* y);
/* x <- x + f(x, (v, delta)): the discrete plant (4)-(6) with the model's dt and wheelbase. */
void replay_world_step(double x[REPLAY_WORLD_STATES], double v, double delta);
/* The signed cross-track error of x against the whole true path (a global projection, as the
   simulator's truth): 1, or 0 when x is not finite. */
int replay_world_path_error(const double x[REPLAY_WORLD_STATES], double* d);

#ifdef __cplusplus
}
#endif

#endif
