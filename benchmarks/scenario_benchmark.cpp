// Whole closed-loop scenario (plant + runtime + logging), as spoofguard-sim runs it.
#include <benchmark/benchmark.h>

#include "spoofguard/models/scenario.hpp"
#include "spoofguard/verify/gains_record.hpp"
#include "spoofguard/verify/simulation.hpp"

namespace {

void BM_PaperObserverFeedbackScenario(benchmark::State& state) {
  namespace sm = spoofguard::models;
  namespace sv = spoofguard::verify;
  const sm::Scenario scenario =
      sm::load_scenario(SPOOFGUARD_SOURCE_DIR "/models/scenarios/paper_observer_feedback.toml");
  const sv::GainsRecord gains = sv::load_gains_record(scenario.gains_file, scenario.model);
  int steps = 0;
  for (auto _ : state) {
    const sv::SimulationResult result = sv::simulate(scenario, gains);
    steps = result.metrics.steps;
    benchmark::DoNotOptimize(result.metrics.rmse_d);
  }
  state.counters["steps"] = steps;
  state.counters["ns_per_step"] = benchmark::Counter(
      static_cast<double>(steps) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PaperObserverFeedbackScenario)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
