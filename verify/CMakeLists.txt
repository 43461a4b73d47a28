# verify: the checks only: (27) and its certificate, Assumption 3, detectability, alpha (32),
# the simulation evidence on runtime::Observer, identifiability, realizable (Theorem R).
spoofguard_add_area(verify
  SOURCES
  src/lmi.cpp
  src/negative_definite.cpp
  src/cholmod_cholesky.cpp
  src/multiplier_search.cpp
  src/assumption3.cpp
  src/structure_check.cpp
  src/detectability.cpp
  src/alpha_check.cpp
  src/error_simulation.cpp
  src/identifiability.cpp
  src/sampling_pattern.cpp
  src/realizable_quotient.cpp
  src/realizable_problem.cpp
  src/realizable_rounding.cpp
  src/realizable.cpp
  src/barrier_sdp.cpp
  src/sdpa_writer.cpp
  src/verification.cpp
  src/verification_report.cpp
  PUBLIC spoofguard::sim spoofguard::models spoofguard::runtime spoofguard::common Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json NLopt::nlopt CHOLMOD::CHOLMOD
)

