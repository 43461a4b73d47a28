// Links spoofguard::runtime from add_subdirectory and runs one observer step with hand-written
// gains of the paper's car (x, y measured, both attacked): exit 0 when the step is ok and the
// estimate moved as (4)-(6) say.
#include <cmath>
#include <cstdio>

#include "spoofguard/runtime/runtime.hpp"

int main() {
  namespace rt = spoofguard::runtime;
  rt::Gains<float, 3, 2, 2> gains{};
  gains.dt = 0.05f;
  for (int i = 0; i < 3; ++i) gains.A[i][i] = 1.0f;
  gains.C[0][0] = gains.C[1][1] = 1.0f;
  gains.Phi[0][0] = gains.Phi[1][1] = 1.0f;
  gains.A_ft[0][0] = gains.A_ft[1][1] = 0.5f;
  gains.initial_state_map[0][0] = gains.initial_state_map[1][1] = 1.0f;
  gains.vehicle = {3.0f, 2.0f, 0.6283185f};
  rt::Observer<float, 3, 2, 2> observer(gains);
  if (observer.initialize({0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}) != rt::StepStatus::kOk) return 1;
  // No correction gain: x^ dead-reckons, 2 m/s straight ahead for dt: 0.1 m along x.
  if (observer.step({0.0f, 0.0f}, {2.0f, 0.0f}) != rt::StepStatus::kOk) return 1;
  const float x = observer.state_estimate()[0];
  std::printf("runtime_only_consumer: x^ after one step = %.4f m (expected 0.1000)\n", static_cast<double>(x));
  return std::fabs(x - 0.1f) < 1e-6f ? 0 : 1;
}
