# synth: the margin and leak problems, the Ipopt and NLopt adapters, the Q search, synthesis.
spoofguard_add_area(synth
  SOURCES
  src/margin_problem.cpp
  src/margin_solver.cpp
  src/ipopt_solver.cpp
  src/nlopt_solver.cpp
  src/sdpa_export.cpp
  src/q_search.cpp
  src/synthesis.cpp
  src/realizable_synthesis.cpp
  src/realizable_objectives.cpp
  src/synthesis_report.cpp
  src/design_advice.cpp
  src/leak_objective.cpp
  PUBLIC spoofguard::verify spoofguard::codegen spoofguard::models Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::IPOPT NLopt::nlopt
)

