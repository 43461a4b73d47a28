# Tests for synth/: the margin problem, the solvers against CSDP, the Q search, the leak objective, the NLopt callback guard.

spoofguard_add_test(synth_q_search_test
  SOURCES q_search_test.cpp
  LIBS spoofguard::synth)

# Cross-checks of the margin problem against CSDP (Debian's coinor-csdp, scripts/install-deps),
# which reads the SDPA file synth exports.
find_program(SPOOFGUARD_CSDP csdp REQUIRED)
add_library(synth_test_support STATIC ../support/csdp_runner.cpp ../support/random_generic_models.cpp)
target_link_libraries(synth_test_support PUBLIC Eigen3::Eigen)
target_compile_features(synth_test_support PUBLIC cxx_std_17)
target_compile_definitions(synth_test_support PRIVATE SPOOFGUARD_CSDP="${SPOOFGUARD_CSDP}")
spoofguard_warnings(synth_test_support)

spoofguard_add_test(synth_margin_problem_test
  SOURCES margin_problem_test.cpp
  LIBS spoofguard::synth)

spoofguard_add_test(synth_sdpa_export_test
  SOURCES sdpa_export_test.cpp
  LIBS spoofguard::synth synth_test_support)

spoofguard_add_test(synth_solver_agreement_test
  SOURCES solver_agreement_test.cpp
  LIBS spoofguard::synth synth_test_support)

spoofguard_add_test(synth_leak_objective_test SOURCES leak_objective_test.cpp LIBS spoofguard::synth)
spoofguard_add_test(synth_synthesis_options_test SOURCES synthesis_options_test.cpp LIBS spoofguard::synth)
spoofguard_add_test(synth_realizable_synthesis_test SOURCES realizable_synthesis_test.cpp LIBS spoofguard::synth)
spoofguard_add_test(synth_design_advice_test SOURCES design_advice_test.cpp LIBS spoofguard::synth)
spoofguard_add_test(synth_realizable_objectives_test SOURCES realizable_objectives_test.cpp LIBS spoofguard::synth)
# The NLopt callback guard (synth/src/nlopt_guard.hpp), a private header tested directly.
spoofguard_add_test(synth_nlopt_guard_test SOURCES nlopt_guard_test.cpp LIBS spoofguard::common NLopt::nlopt)
