#pragma once
// A model of kind "generic" (x_{k+1} = A x_k + f, f unknown to spoofguard) written inline for tests:
// matrices as TOML arrays, rho = beta = eta = 0, multipliers 1, dt = 0.1.
#include <string>

#include "spoofguard/models/model.hpp"

namespace spoofguard::model_test {

inline models::Model generic_model(const std::string& A, const std::string& C, const std::string& Phi,
                                   const std::string& A_f) {
  return models::parse_model("[model]\nname = \"g\"\nkind = \"generic\"\ndt = 0.1\n[linear]\nA = " + A +
                                 "\n[sensors]\nC = " + C + "\nPhi = " + Phi + "\nA_f = " + A_f +
                                 "\n[assumption3]\nrho = 0\nbeta = 0\neta = 0\n[lmi]\nepsilon1 = 1\n"
                                 "epsilon2 = 1\nnu = 1\n",
                             "inline.toml");
}

}  // namespace spoofguard::model_test
