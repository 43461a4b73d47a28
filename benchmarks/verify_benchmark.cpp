// spoofguard-verify's costs (docs/performance.md): the LMI (27) certificate by size and backend, the
// Assumption-3 search, and a whole verify_gains run on the paper's and the heading model's gains.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include "spoofguard/verify/assumption3.hpp"
#include "spoofguard/verify/lmi.hpp"
#include "spoofguard/verify/verification.hpp"

namespace sv = spoofguard::verify;
namespace sm = spoofguard::models;

namespace {

// (27) for a block-sparse, clearly feasible instance of size p: K = I, Aa = 0.1 x a tridiagonal
// matrix, Ca = [0 I_m] with m = p / 2, L = 0 (so P = 0.1 tridiag), c1 = 0.1, c4 = -2.
Eigen::MatrixXd feasible_lmi(int p, double& formation_bound) {
  sm::AugmentedSystem s;
  const int m = p / 2;
  s.Aa = Eigen::MatrixXd::Zero(p, p);
  for (int i = 0; i < p; ++i) {
    s.Aa(i, i) = 0.1;
    if (i + 1 < p) s.Aa(i, i + 1) = 0.05, s.Aa(i + 1, i) = -0.05;
  }
  s.Ca = Eigen::MatrixXd::Zero(m, p);
  s.Ca.rightCols(m).setIdentity();
  const Eigen::MatrixXd K = Eigen::MatrixXd::Identity(p, p);
  const Eigen::MatrixXd L = Eigen::MatrixXd::Zero(m, p);
  sv::LmiConstants c;
  c.rho = 0.0, c.beta = 0.0, c.eta = 0.5, c.epsilon1 = 1.0, c.epsilon2 = 2.0, c.nu = 0.1;
  formation_bound = sv::lmi27_formation_error_bound(s, K, L, c);
  return sv::assemble_lmi27(s, K, L, c);
}

void BM_Certificate(benchmark::State& state, sv::CholeskyBackend backend) {
  const int p = static_cast<int>(state.range(0));
  double bound = 0;
  const Eigen::MatrixXd M = feasible_lmi(p, bound);
  for (auto _ : state) {
    const sv::NegativeDefiniteCertificate c = sv::certify_negative_definite(M, bound, backend);
    if (c.definiteness != sv::Definiteness::kCertified) state.SkipWithError("not certified");
    benchmark::DoNotOptimize(c.tau);
  }
  state.counters["N"] = 3.0 * p;
}
void BM_CertificateDense(benchmark::State& state) { BM_Certificate(state, sv::CholeskyBackend::kDense); }
void BM_CertificateCholmod(benchmark::State& state) { BM_Certificate(state, sv::CholeskyBackend::kCholmod); }
BENCHMARK(BM_CertificateDense)->Arg(5)->Arg(20)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CertificateCholmod)->Arg(5)->Arg(20)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_Assumption3Paper(benchmark::State& state) {
  const sm::Model model = sm::load_model(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  for (auto _ : state) benchmark::DoNotOptimize(sv::check_assumption3(model).rho_tight);
}
BENCHMARK(BM_Assumption3Paper)->Unit(benchmark::kMillisecond);

void BM_VerifyGains(benchmark::State& state, const char* model_file, const char* gains_file) {
  const sm::Model model = sm::load_model(model_file);
  const spoofguard::models::GainsRecord gains = spoofguard::models::load_gains_record(gains_file, model);
  for (auto _ : state) benchmark::DoNotOptimize(sv::verify_gains(model, gains).verdict);
}
BENCHMARK_CAPTURE(BM_VerifyGains, paper, SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml",
                  SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_VerifyGains, heading, SPOOFGUARD_SOURCE_DIR "/models/car_like_heading.toml",
                  SPOOFGUARD_SOURCE_DIR "/models/gains/heading_hand_gains.json")
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
