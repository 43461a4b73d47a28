# Tests for sim/: the closed loop, its disturbances and the chi-square anchor.
spoofguard_add_test(sim_simulation_test SOURCES simulation_test.cpp LIBS spoofguard::sim)
spoofguard_add_test(sim_disturbance_simulation_test SOURCES disturbance_simulation_test.cpp LIBS spoofguard::sim)
spoofguard_add_test(sim_chi_square_anchor_test SOURCES chi_square_anchor_test.cpp LIBS spoofguard::sim)
# Gains for the vehicles' scenarios (models/scenarios/vehicles/ name no record): synthesized and
# verified at build time from every models/vehicles/*.toml, as a user's build would.
file(GLOB vehicle_models CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/models/vehicles/*.toml")
set(vehicle_gains_targets "")
set(vehicle_gains_records "")
foreach(vehicle_model IN LISTS vehicle_models)
  get_filename_component(vehicle "${vehicle_model}" NAME_WE)
  spoofguard_generate_gains(TARGET sim_test_${vehicle}_gains MODEL "${vehicle_model}")
  list(APPEND vehicle_gains_targets sim_test_${vehicle}_gains)
  list(APPEND vehicle_gains_records "$<TARGET_PROPERTY:sim_test_${vehicle}_gains,SPOOFGUARD_GAINS_RECORD>")
endforeach()
string(JOIN "|" vehicle_gains_records ${vehicle_gains_records})

# The simulator against the firmware's call sequence over runtime::ControlLoop, on every shipped
# scenario; the scenarios that name no record run with the ones synthesized at build time.
spoofguard_add_test(sim_control_loop_equivalence_test SOURCES control_loop_equivalence_test.cpp
  LIBS spoofguard::sim spoofguard::heading_gains ${vehicle_gains_targets})
target_compile_definitions(sim_control_loop_equivalence_test PRIVATE
  SPOOFGUARD_HEADING_GAINS_RECORD="$<TARGET_PROPERTY:spoofguard_heading_gains,SPOOFGUARD_GAINS_RECORD>"
  SPOOFGUARD_VEHICLE_GAINS_RECORDS="${vehicle_gains_records}")

# The measurement of docs/robustness.md, "Causal odometry: what changed": the old, lagged firmware
# sequence against the odometry tick, on a campaign or the shipped scenarios. The test runs a few
# campaign runs: the odometry tick must equal spoofguard-sim bit for bit on each (exit 1 otherwise).
add_executable(sim_lagged_odometry_measurement lagged_odometry_measurement.cpp)
target_link_libraries(sim_lagged_odometry_measurement PRIVATE spoofguard::campaign spoofguard::heading_gains
  ${vehicle_gains_targets})
target_include_directories(sim_lagged_odometry_measurement PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
target_compile_definitions(sim_lagged_odometry_measurement PRIVATE
  SPOOFGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPOOFGUARD_HEADING_GAINS_RECORD="$<TARGET_PROPERTY:spoofguard_heading_gains,SPOOFGUARD_GAINS_RECORD>"
  SPOOFGUARD_VEHICLE_GAINS_RECORDS="${vehicle_gains_records}")
spoofguard_warnings(sim_lagged_odometry_measurement)
add_test(NAME sim_lagged_odometry_measurement
         COMMAND sim_lagged_odometry_measurement --campaign "${PROJECT_SOURCE_DIR}/models/campaigns/odometry.toml" --runs 3)
