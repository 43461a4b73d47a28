# Tests for sim/: the closed loop, its disturbances and the chi-square anchor.
spoofguard_add_test(sim_simulation_test SOURCES simulation_test.cpp LIBS spoofguard::sim)
spoofguard_add_test(sim_disturbance_simulation_test SOURCES disturbance_simulation_test.cpp LIBS spoofguard::sim)
# The simulator against the firmware's call sequence over runtime::ControlLoop, on every shipped
# scenario; the heading scenario names no record and runs with the one synthesized at build time.
spoofguard_add_test(sim_control_loop_equivalence_test SOURCES control_loop_equivalence_test.cpp
  LIBS spoofguard::sim spoofguard::heading_gains)
target_compile_definitions(sim_control_loop_equivalence_test PRIVATE
  SPOOFGUARD_HEADING_GAINS_RECORD="$<TARGET_PROPERTY:spoofguard_heading_gains,SPOOFGUARD_GAINS_RECORD>")
