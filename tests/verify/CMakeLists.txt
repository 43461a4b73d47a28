spoofguard_add_test(verify_simulation_test SOURCES simulation_test.cpp LIBS spoofguard::verify)

spoofguard_add_test(verify_sim_tool_test SOURCES sim_tool_test.cpp LIBS spoofguard::verify)
target_compile_definitions(verify_sim_tool_test PRIVATE SPOOFGUARD_SIM="$<TARGET_FILE:spoofguard-sim>")
add_dependencies(verify_sim_tool_test spoofguard-sim)

spoofguard_add_test(verify_gains_record_test SOURCES gains_record_test.cpp LIBS spoofguard::verify)
