// Code the runtime must never hold, one finding per kind the static analysis of the runtime
// looks for (run.sh and check_loops.py, tests runtime_clang_tidy_catches, runtime_cppcheck_catches
// and runtime_bounded_loops_catches): each must
// be reported by name, so that zero findings on the runtime means something. Never compiled.
#include <cstdlib>
#include <utility>

namespace planted {

// bugprone-integer-division: 1 / 2 is 0 before it becomes a float.
float half_of(float x) { return static_cast<float>(1 / 2) * x; }

// cert-flp30-c: a loop counted by a float (the number of iterations depends on rounding).
int count_tenths() {
  int count = 0;
  for (float t = 0.0f; t < 1.0f; t += 0.1f) ++count;
  return count;
}

// performance-move-const-arg: a move that copies.
int moved(const int value) {
  const int copy = std::move(value);
  return copy;
}

// cppcoreguidelines-no-malloc (and cppcoreguidelines-owning-memory): the heap.
void* scratch() { return std::malloc(16); }

// cppcoreguidelines-init-variables; cppcheck uninitvar: read before written.
int uninitialized(bool flag) {
  int value;
  if (flag) value = 1;
  return value;
}

// cppcheck arrayIndexOutOfBounds: one past the end.
int past_the_end() {
  int values[4] = {1, 2, 3, 4};
  return values[4];
}

// check_loops.py: a loop bounded by a condition on data.
int halvings(unsigned value) {
  int count = 0;
  while (value > 1u) {
    value /= 2u;
    ++count;
  }
  return count;
}

}  // namespace planted
