// Build-time generator for synth_provenance_header_test: renders two headers with a
// SynthesisProvenance (what spoofguard-synth writes) into the directory given as argv[1]:
//   synth_certified_gains.hpp      certified, Scalar = double, ipopt
//   synth_not_certified_gains.hpp  NOT CERTIFIED, Scalar = float, nlopt
// and their records, so that the test can compile them both into one program.
#include <exception>
#include <iostream>
#include <random>

#include "emitter_fixtures.hpp"
#include "spoofguard/codegen/emitter.hpp"

int main(int argc, char** argv) {
  namespace codegen = spoofguard::codegen;
  namespace ts = spoofguard::test_support;
  if (argc != 2) {
    std::cerr << "usage: synth_header_generator OUT_DIR\n";
    return 2;
  }
  try {
    for (const bool certified : {true, false}) {
      std::mt19937_64 rng(certified ? 101 : 202);
      const spoofguard::models::Model model =
          ts::heading_model(rng, certified ? "synth_certified" : "synth_not_certified");
      const Eigen::MatrixXd K = ts::random_spd(rng, model.p());
      const Eigen::MatrixXd L = ts::random_matrix(rng, model.m(), model.p());
      const Eigen::MatrixXd Q = ts::random_spd(rng, model.p());
      const codegen::SynthesisProvenance s = ts::example_synthesis(
          rng, certified, certified ? "double" : "float", certified ? "ipopt" : "nlopt");
      codegen::write_emitted(codegen::render_gains(model, K, L, Q, {{}, {}, s}), argv[1]);
    }
  } catch (const std::exception& e) {
    std::cerr << "synth_header_generator: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
