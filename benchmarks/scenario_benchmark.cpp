// Whole closed-loop scenario (plant + runtime + logging), as spoofguard-sim runs it.
#include <benchmark/benchmark.h>

#include "spoofguard/models/scenario.hpp"
#include "spoofguard/models/gains_record.hpp"
#include "spoofguard/sim/simulation.hpp"

namespace {

void BM_PaperObserverFeedbackScenario(benchmark::State& state) {
  namespace sm = spoofguard::models;
  const sm::Scenario scenario =
      sm::load_scenario(SPOOFGUARD_SOURCE_DIR "/models/scenarios/paper_observer_feedback.toml");
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(scenario.gains_file, scenario.model);
  int steps = 0;
  for (auto _ : state) {
    const spoofguard::sim::SimulationResult result = spoofguard::sim::simulate(scenario, gains);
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
