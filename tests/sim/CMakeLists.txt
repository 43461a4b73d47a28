# Tests for sim/: the closed loop, its disturbances and the chi-square anchor.
spoofguard_add_test(sim_simulation_test SOURCES simulation_test.cpp LIBS spoofguard::sim)
spoofguard_add_test(sim_disturbance_simulation_test SOURCES disturbance_simulation_test.cpp LIBS spoofguard::sim)
