#pragma once
// Reference path of the path-following problem (2): a polyline of waypoints with a fixed capacity
// (storage inside the object, no heap), open or closed, and an incremental projection onto it
// giving the signed cross-track error d, the path heading phi_p and psi = wrap(phi - phi_p).

#include <cmath>
#include <cstddef>

#include "spoofguard/runtime/status.hpp"
#include "spoofguard/runtime/vector.hpp"

namespace spoofguard::runtime {

/// One segment of a path, from waypoint i to waypoint i+1 (the closing segment of a closed path
/// goes from the last waypoint to the first). Precomputed when the waypoint is added, so that a
/// projection needs no trig and no division. Every member defaults to 0 (ux too: the Path sets the
/// direction of each segment it counts before any use) so that a default Path is all zero bytes, and
/// a static one is placed in .bss, not copied from flash at startup.
template <typename Scalar>
struct PathSegment {
  Scalar x0 = 0;       ///< start point (waypoint i)
  Scalar y0 = 0;
  Scalar ux = 0;       ///< unit direction (cos phi_p, sin phi_p), set with the segment
  Scalar uy = 0;
  Scalar length = 0;   ///< >= 0; 0 for a degenerate segment (repeated waypoint)
  Scalar s0 = 0;       ///< arc length of the path at the start point
  Scalar heading = 0;  ///< phi_p in (-pi, pi]; a degenerate segment inherits its neighbour's
};

/// Result of projecting a pose (x, y, phi) onto a path.
template <typename Scalar>
struct PathProjection {
  Scalar d = 0;            ///< signed cross-track error (2) [m], POSITIVE LEFT of the travel direction
  Scalar psi = 0;          ///< wrap(phi - phi_p) in (-pi, pi] (2)
  Scalar phi_p = 0;        ///< path heading at the foot point
  Scalar s = 0;            ///< arc length of the foot point, in [0, length()]
  Scalar x_p = 0;          ///< foot point (closest point of the path)
  Scalar y_p = 0;
  std::size_t segment = 0; ///< index of the segment holding the foot point
  bool at_end = false;     ///< open path only: the projection reached the end of the last segment
  bool reacquired = false; ///< this projection left the tracked segment for a nearer one (re-acquisition)
};

/// Polyline of at most Capacity waypoints. Open: segments 0 .. size()-2. Closed: one more segment
/// from the last waypoint back to the first. Consecutive equal waypoints give zero-length
/// (degenerate) segments: allowed, never divided by, never selected by the projection (a run of
/// more repeated waypoints than the tracker's window is the caller's problem: the window counts
/// segments, repeated or not).
template <typename Scalar, std::size_t Capacity>
class Path {
  static_assert(Capacity >= 2, "a path needs room for at least two waypoints");

 public:
  using Segment = PathSegment<Scalar>;
  static constexpr std::size_t kCapacity = Capacity;

  constexpr Path() noexcept = default;
  explicit constexpr Path(bool closed) noexcept : closed_(closed) {}

  /// Appends a waypoint. Returns false (path unchanged) when full or when x or y is not finite.
  bool push_back(Scalar x, Scalar y) noexcept {
    if (size_ >= Capacity || !std::isfinite(x) || !std::isfinite(y)) return false;
    Segment& s = segments_[size_];
    s.x0 = x;
    s.y0 = y;
    ++size_;
    if (size_ >= 2) {
      set_segment(size_ - 2, x, y);
      set_segment(size_ - 1, segments_[0].x0, segments_[0].y0);  // closing segment
    }
    return true;
  }

  void clear() noexcept {
    size_ = 0;
    first_proper_plus_one_ = 0;
  }
  void set_closed(bool closed) noexcept { closed_ = closed; }

  bool closed() const noexcept { return closed_; }
  std::size_t size() const noexcept { return size_; }  ///< number of waypoints
  static constexpr std::size_t capacity() noexcept { return Capacity; }

  /// Number of segments: size()-1 (open) or size() (closed); 0 with fewer than two waypoints.
  std::size_t segment_count() const noexcept {
    if (size_ < 2) return 0;
    return closed_ ? size_ : size_ - 1;
  }

  /// Total arc length (closed: including the closing segment).
  Scalar length() const noexcept {
    if (size_ < 2) return Scalar(0);
    const Segment& last = segments_[size_ - 1];
    return closed_ ? last.s0 + last.length : last.s0;
  }

  /// At least two waypoints and a positive, finite length: the projection can run.
  bool valid() const noexcept {
    const Scalar len = length();
    return size_ >= 2 && len > Scalar(0) && std::isfinite(len);
  }

  /// Segment i (0 <= i < segment_count()); unchecked.
  const Segment& segment(std::size_t i) const noexcept { return segments_[i]; }
  Scalar waypoint_x(std::size_t i) const noexcept { return segments_[i].x0; }
  Scalar waypoint_y(std::size_t i) const noexcept { return segments_[i].y0; }

 private:
  // Segment i from waypoint i to (xe, ye); also sets its arc length and, for a degenerate segment,
  // its heading (inherited from segment i-1; leading degenerate segments are back-filled from the
  // first proper one when it arrives).
  void set_segment(std::size_t i, Scalar xe, Scalar ye) noexcept {
    Segment& s = segments_[i];
    const Scalar dx = xe - s.x0;
    const Scalar dy = ye - s.y0;
    const Scalar len = std::hypot(dx, dy);
    s.length = len;
    s.s0 = (i == 0) ? Scalar(0) : segments_[i - 1].s0 + segments_[i - 1].length;
    if (len > Scalar(0)) {
      s.ux = dx / len;
      s.uy = dy / len;
      s.heading = std::atan2(dy, dx);
      if (s.heading <= -detail::kPi<Scalar>) s.heading = detail::kPi<Scalar>;
      if (first_proper_plus_one_ == 0 || first_proper_plus_one_ > i + 1) {
        for (std::size_t j = 0; j < i; ++j) copy_direction(segments_[j], s);
        first_proper_plus_one_ = i + 1;
      }
    } else if (i > 0) {
      copy_direction(s, segments_[i - 1]);
    } else if (first_proper_plus_one_ != 0) {
      copy_direction(s, segments_[first_proper_plus_one_ - 1]);
    } else {
      s.ux = Scalar(1);
      s.uy = Scalar(0);
      s.heading = Scalar(0);
    }
  }

  static void copy_direction(Segment& to, const Segment& from) noexcept {
    to.ux = from.ux;
    to.uy = from.uy;
    to.heading = from.heading;
  }

  Segment segments_[Capacity]{};
  std::size_t size_ = 0;
  // 1 + index of the first segment with positive length, 0 for none yet (a zero sentinel, so that a
  // default Path is all zero bytes: see PathSegment)
  std::size_t first_proper_plus_one_ = 0;
  bool closed_ = false;
};

/// Incremental projection onto a Path: holds the index of the last segment.
///
/// Search (documented cost): the first projection after construction or reset() is a full search
/// over all segments (O(size), once). Every later projection evaluates a fixed window of
/// kWindowBehind segments behind and kWindowAhead segments ahead of the last one (wrapping on a
/// closed path, clamped on an open one), then a local descent from the best of the window that
/// moves at most kMaxDescent further segments while the distance does not increase (forward) or
/// strictly decreases (backward). The cost per step is therefore bounded independently of the
/// path size: at most kWindowBehind + kWindowAhead + 1 + 2 kMaxDescent segment evaluations, each a
/// handful of multiplications and no trig. The projection is local: it follows the segment it
/// locked on and does not jump to a distant part of the path that happens to come close (a
/// self-approaching path is followed in order), which is what a path follower wants.
///
/// Re-acquisition (bounded): when the local search ends farther than reacquire_distance() from
/// the path (the vehicle was pushed away from the segment it tracks), every segment is evaluated
/// once more (at most Capacity - 1 + closed, a compile-time bound) and the nearest is taken
/// (PathProjection::reacquired) when it is within reacquire_distance() or at least
/// kReacquireMargin nearer than the tracked one (hysteresis). Within that distance the local rule above holds
/// unchanged. Worst case per projection: kWindowBehind + kWindowAhead + 1 + 2 kMaxDescent + Capacity
/// segment evaluations, no allocation. set_reacquire_distance(+inf) restores the purely local tracker.
///
/// The path must outlive the tracker. Appending waypoints keeps the tracker valid; clear() needs
/// reset().
template <typename Scalar, std::size_t Capacity>
class PathTracker {
 public:
  using PathType = Path<Scalar, Capacity>;
  static constexpr std::size_t kWindowBehind = 2;
  static constexpr std::size_t kWindowAhead = 8;
  static constexpr std::size_t kMaxDescent = 32;
  /// [m]: farther than this from the tracked segment, the tracker looks for a nearer one. Well
  /// above the cross-track errors of normal tracking. Nothing checks a path's geometry against
  /// it: two parts of a path closer than twice this distance can both be within it, and the
  /// nearer is taken; beyond it, kReacquireMargin keeps noise from trading them.
  static constexpr Scalar kDefaultReacquireDistance = Scalar(5);
  /// [m]: the hysteresis of re-acquisition. A nearest segment that is itself farther than
  /// reacquire_distance() is taken only when it is at least this much nearer than the tracked one,
  /// so that pose noise on a line equidistant from two parts of the path (the midline between
  /// the legs of an out-and-back path) cannot make the tracker switch back and forth, each switch
  /// turning psi by pi.
  static constexpr Scalar kReacquireMargin = Scalar(1);

  explicit PathTracker(const PathType& path) noexcept : path_(&path) {}
  explicit PathTracker(const PathType&& path) = delete;  // it keeps a pointer: no temporary path

  /// Sets the re-acquisition distance [m]: > 0, +inf for never. Returns false (unchanged) for NaN
  /// or a value <= 0.
  bool set_reacquire_distance(Scalar metres) noexcept {
    if (!(metres > Scalar(0))) return false;
    reacquire_distance_ = metres;
    return true;
  }
  Scalar reacquire_distance() const noexcept { return reacquire_distance_; }

  /// Forget the last segment: the next projection is a full search.
  void reset() noexcept { locked_ = false; }
  /// Start the next search around segment `segment` (clamped to the path).
  void reset(std::size_t segment) noexcept {
    last_ = segment;
    locked_ = true;
  }

  bool locked() const noexcept { return locked_; }
  std::size_t segment() const noexcept { return last_; }
  const PathType& path() const noexcept { return *path_; }

  /// (2) with the errata: projects (x, y, phi) onto the path. Returns kOk, kInputNotFinite
  /// (non-finite pose: `out` and the tracker unchanged) or kInvalidParameters (path has fewer than
  /// two waypoints or zero length). Reaching the end of an open path is reported in out.at_end
  /// with status kOk (the PathFollower turns it into kPathEnd).
  StepStatus project(Scalar x, Scalar y, Scalar phi, PathProjection<Scalar>& out) noexcept {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(phi)) {
      return StepStatus::kInputNotFinite;
    }
    const PathType& path = *path_;
    if (!path.valid()) return StepStatus::kInvalidParameters;
    const std::size_t n = path.segment_count();
    const bool closed = path.closed();

    Candidate best;
    bool reacquired = false;
    if (!locked_ || last_ >= n) {
      for (std::size_t i = 0; i < n; ++i) consider(path, i, x, y, best);
    } else {
      const std::size_t window = kWindowBehind + kWindowAhead + 1;
      if (closed) {
        const std::size_t count = window < n ? window : n;
        std::size_t i = (last_ + n - (kWindowBehind % n)) % n;
        // cppcheck-suppress knownConditionTrueFalse ; a false positive: here last_ < n, so count >= 1
        for (std::size_t k = 0; k < count; ++k) {
          consider(path, i, x, y, best);
          i = (i + 1 == n) ? 0 : i + 1;
        }
      } else {
        const std::size_t lo = last_ >= kWindowBehind ? last_ - kWindowBehind : 0;
        const std::size_t hi = (last_ + kWindowAhead < n) ? last_ + kWindowAhead : n - 1;
        for (std::size_t i = lo; i <= hi; ++i) consider(path, i, x, y, best);
      }
      if (best.set) {
        descend(path, n, closed, x, y, best);
        reacquired = reacquire(path, n, x, y, best);
      } else {  // only after reset(segment) into a long run of repeated waypoints
        for (std::size_t i = 0; i < n; ++i) consider(path, i, x, y, best);
      }
    }

    last_ = best.index;
    locked_ = true;
    fill(path, best, x, y, phi, out);
    out.reacquired = reacquired;
    return StepStatus::kOk;
  }

  /// Overload taking a pose vector [x, y, phi].
  StepStatus project(const Vector<Scalar, 3>& pose, PathProjection<Scalar>& out) noexcept {
    return project(pose[0], pose[1], pose[2], out);
  }

 private:
  struct Candidate {
    Scalar dist2 = Scalar(0);
    Scalar t = Scalar(0);  // unclamped parameter along the segment [m]
    std::size_t index = 0;
    bool set = false;
  };

  static Candidate evaluate(const PathType& path, std::size_t i, Scalar x, Scalar y) noexcept {
    const PathSegment<Scalar>& s = path.segment(i);
    const Scalar px = x - s.x0;
    const Scalar py = y - s.y0;
    const Scalar t = px * s.ux + py * s.uy;
    const Scalar tc = t < Scalar(0) ? Scalar(0) : (t > s.length ? s.length : t);
    const Scalar ex = px - tc * s.ux;
    const Scalar ey = py - tc * s.uy;
    Candidate c;
    c.dist2 = ex * ex + ey * ey;
    c.t = t;
    c.index = i;
    c.set = true;
    return c;
  }

  // Degenerate (zero-length) segments are never selected: a repeated waypoint is the end point of
  // its proper neighbours, which carry the heading. Strictly closer wins (first one on a tie).
  static void consider(const PathType& path, std::size_t i, Scalar x, Scalar y,
                       Candidate& best) noexcept {
    if (!(path.segment(i).length > Scalar(0))) return;
    const Candidate c = evaluate(path, i, x, y);
    if (!best.set || c.dist2 < best.dist2) best = c;
  }

  // Re-acquisition: the local result is farther than reacquire_distance_ from (x, y); a full pass
  // over the n <= Capacity segments finds the nearest, taken when it is strictly nearer and either
  // within reacquire_distance_ (the vehicle is near that part of the path) or kReacquireMargin
  // nearer (hysteresis: two parts about equally far never trade places on noise).
  bool reacquire(const PathType& path, std::size_t n, Scalar x, Scalar y, Candidate& best) const noexcept {
    const Scalar limit2 = reacquire_distance_ * reacquire_distance_;
    if (!(best.dist2 > limit2)) return false;
    Candidate nearest;
    for (std::size_t i = 0; i < n; ++i) consider(path, i, x, y, nearest);
    if (!nearest.set || !(nearest.dist2 < best.dist2)) return false;
    const Scalar with_margin = std::sqrt(nearest.dist2) + kReacquireMargin;
    if (!(nearest.dist2 <= limit2) && !(with_margin * with_margin <= best.dist2)) return false;
    best = nearest;
    return true;
  }

  // Local descent from the best of the window, at most kMaxDescent segments each way: forward
  // while the distance does not increase, backward while it strictly decreases; degenerate
  // segments are walked over (distance may tie) but never selected.
  static void descend(const PathType& path, std::size_t n, bool closed, Scalar x, Scalar y,
                      Candidate& best) noexcept {
    Candidate cur = best;
    for (std::size_t k = 0; k < kMaxDescent; ++k) {
      std::size_t next = 0;
      if (cur.index + 1 < n) {
        next = cur.index + 1;
      } else if (closed) {
        next = 0;
      } else {
        break;
      }
      const Candidate c = evaluate(path, next, x, y);
      if (!(c.dist2 <= cur.dist2)) break;
      cur = c;
      if (path.segment(next).length > Scalar(0) && c.dist2 < best.dist2) best = c;
    }
    cur = best;
    for (std::size_t k = 0; k < kMaxDescent; ++k) {
      std::size_t prev = 0;
      if (cur.index > 0) {
        prev = cur.index - 1;
      } else if (closed) {
        prev = n - 1;
      } else {
        break;
      }
      const bool proper = path.segment(prev).length > Scalar(0);
      const Candidate c = evaluate(path, prev, x, y);
      if (proper ? !(c.dist2 < cur.dist2) : !(c.dist2 <= cur.dist2)) break;
      cur = c;
      if (proper && c.dist2 < best.dist2) best = c;
    }
  }

  static void fill(const PathType& path, const Candidate& c, Scalar x, Scalar y, Scalar phi,
                   PathProjection<Scalar>& out) noexcept {
    const PathSegment<Scalar>& s = path.segment(c.index);
    const bool interior = c.t > Scalar(0) && c.t < s.length;
    const Scalar tc = c.t < Scalar(0) ? Scalar(0) : (c.t > s.length ? s.length : c.t);
    const Scalar fx = s.x0 + tc * s.ux;
    const Scalar fy = s.y0 + tc * s.uy;
    const Scalar ex = x - fx;
    const Scalar ey = y - fy;
    const Scalar cross = s.ux * ey - s.uy * ex;  // > 0: left of the travel direction
    out.d = interior ? cross : std::copysign(std::sqrt(ex * ex + ey * ey), cross);
    out.phi_p = s.heading;
    out.psi = wrap_angle(phi - s.heading);
    out.s = s.s0 + tc;
    out.x_p = fx;
    out.y_p = fy;
    out.segment = c.index;
    out.at_end = !path.closed() && c.t >= s.length && s.s0 + s.length >= path.length();
  }

  const PathType* path_;
  std::size_t last_ = 0;
  Scalar reacquire_distance_ = kDefaultReacquireDistance;
  bool locked_ = false;
};

}  // namespace spoofguard::runtime
