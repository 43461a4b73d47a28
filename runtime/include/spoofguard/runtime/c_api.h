/* spoofguard's C API: one control loop (runtime::ControlLoop in float, docs/firmware.md "The C
   API"), for firmware written in C. C99; no heap, no exceptions, every call returns.

   A C compiler cannot instantiate the C++ templates, so exactly one C++ translation unit of the
   firmware instantiates the loop for its generated gains and defines these functions:

       #include "car_like_heading_gains.hpp"            // spoofguard_generate_gains(... SCALAR float)
       #include "spoofguard/runtime/c_api_loop.hpp"
       SPOOFGUARD_DEFINE_C_API(spoofguard::gains::car_like_heading, 16)   // gains namespace, path capacity

   The loop is one static object inside that translation unit (the API drives one vehicle), so
   the C side never needs its size, which depends on the gains. Sizes that do depend on the gains
   (states N, outputs M, attack channels Q) are passed with every array and checked: a wrong
   count is SPOOFGUARD_INVALID_PARAMETERS and nothing is read or written.

   Sequence: spoofguard_set_path once (or again to change the path), spoofguard_start with the
   first measurement, then spoofguard_tick every dt of the gains, applying the command until the
   next tick. Use one kind of tick per run: always with odometry, or always without. The functions
   are not reentrant: call them from one task (not also from an interrupt that preempts it). */
#ifndef SPOOFGUARD_RUNTIME_C_API_H
#define SPOOFGUARD_RUNTIME_C_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* runtime::StepStatus (status.hpp), the same values; the table in docs/firmware.md says what the
   firmware does on each. */
enum {
  SPOOFGUARD_OK = 0,                     /* normal step */
  SPOOFGUARD_MEASUREMENT_NOT_FINITE = 1, /* every entry of y NaN/Inf (a dropped sample): predicted only */
  SPOOFGUARD_INPUT_NOT_FINITE = 2,       /* an input (odometry, pose, prior) had a NaN/Inf */
  SPOOFGUARD_NUMERICAL_FAILURE = 3,      /* the update overflowed: state unchanged */
  SPOOFGUARD_NOT_INITIALIZED = 4,        /* tick before a successful start: the command is a stop */
  SPOOFGUARD_INVALID_PARAMETERS = 5,     /* bad gains, bad path, or a wrong array count */
  SPOOFGUARD_PATH_END = 6,               /* the end of an open path: the command is a stop */
  SPOOFGUARD_MEASUREMENT_PARTIAL = 7     /* some entries of y NaN/Inf (channels not sampled this
                                            tick, e.g. a slower sensor): those skipped, the others
                                            corrected */
};
typedef uint8_t spoofguard_status;

/* The sizes the loop was instantiated with. */
typedef struct spoofguard_sizes {
  size_t states;        /* N: the estimate [x, y, heading] */
  size_t outputs;       /* M: entries of a measurement y */
  size_t attacks;       /* Q: entries of the attack estimate theta^ */
  size_t path_capacity; /* most waypoints spoofguard_set_path accepts */
} spoofguard_sizes;

/* What one tick did (runtime::TickResult). */
typedef struct spoofguard_tick_result {
  float v;                    /* traction speed command [m/s], to apply until the next tick */
  float delta;                /* steering angle command [rad] */
  float d;                    /* signed cross-track error (2) of the steered pose [m], positive left */
  float psi;                  /* heading error (2) relative to the path [rad] */
  spoofguard_status follower; /* SPOOFGUARD_OK, _PATH_END (stop), or a safe command's reason */
  spoofguard_status observer; /* the observer step of this tick (odometry tick: the deferred step) */
  uint8_t alarm;              /* 1 while the attack alarm is raised */
  uint8_t saturated;          /* 1 when the steering command was clipped to delta_max */
  uint8_t odometry_rejected;  /* 1 when the odometry was not finite and the command stood in */
} spoofguard_tick_result;

spoofguard_sizes spoofguard_get_sizes(void);

/* The sample time dt of the gains [s]: call spoofguard_tick every dt. */
float spoofguard_dt(void);

/* Loads the path: waypoint_count points, xy = {x0, y0, x1, y1, ...} [m]; closed != 0 joins the
   last point to the first. The loop then needs spoofguard_start again (ticks report
   SPOOFGUARD_NOT_INITIALIZED until then). SPOOFGUARD_INVALID_PARAMETERS when xy is NULL, there are
   fewer than 2 or more than path_capacity points, a coordinate is not finite or the path has zero
   length; the path is then empty. */
spoofguard_status spoofguard_set_path(const float* xy, size_t waypoint_count, int closed);

/* Initializes the observer from the first (unattacked) measurement y0 (output_count == M values)
   and a prior pose [x, y, heading]; the alarm and the path tracker start afresh.
   SPOOFGUARD_INVALID_PARAMETERS when y0 or prior_pose is NULL, output_count is wrong or no valid
   path is loaded (spoofguard_set_path has not succeeded since the last refused one): a loop with
   no path never starts, and its ticks stay stops. A non-finite y0 is
   SPOOFGUARD_MEASUREMENT_NOT_FINITE (y0 must be complete: with a slower channel, start on the
   first tick at which every channel has a sample), a non-finite prior_pose SPOOFGUARD_INPUT_NOT_FINITE. A refused
   start changes nothing. */
spoofguard_status spoofguard_start(const float* y0, size_t output_count, const float prior_pose[3]);

/* One tick, every dt of the gains. y: this tick's measurement (output_count == M values, a NaN
   marks a channel with no sample this tick: a dropout, or a slower sensor that is not due; that
   channel alone is skipped, SPOOFGUARD_MEASUREMENT_PARTIAL). odometry: NULL for the commanded tick (the command is taken as what
   moved the vehicle), or {wheel speed [m/s], steering angle [rad]} measured over the interval since
   the previous tick (the odometry tick: the observer step over that interval happens now, with the
   measurement kept from the previous tick). A wrong output_count is a stop (v = 0, delta = 0)
   with both statuses SPOOFGUARD_INVALID_PARAMETERS; before a successful start, a stop with
   SPOOFGUARD_NOT_INITIALIZED. */
spoofguard_tick_result spoofguard_tick(const float* y, size_t output_count, const float* odometry);

/* The state estimate x^_k = [x, y, heading] the next command is decided on (state_count == N) and
   the attack estimate theta^_k (attack_count == Q). SPOOFGUARD_NOT_INITIALIZED before a successful
   start, SPOOFGUARD_INVALID_PARAMETERS on a wrong count; nothing is written then. */
spoofguard_status spoofguard_estimate(float* x_hat, size_t state_count);
spoofguard_status spoofguard_attack_estimate(float* theta_hat, size_t attack_count);

/* 1 while the attack alarm is raised (the last tick's TickResult alarm). */
uint8_t spoofguard_alarm(void);

/* The status's short name ("ok", "measurement_not_finite", ..., "unknown"): a string literal. */
const char* spoofguard_status_name(spoofguard_status status);

#ifdef __cplusplus
}
#endif

#endif /* SPOOFGUARD_RUNTIME_C_API_H */
