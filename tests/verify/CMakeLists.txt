spoofguard_add_test(verify_simulation_test SOURCES simulation_test.cpp LIBS spoofguard::verify)

spoofguard_add_test(verify_sim_tool_test SOURCES sim_tool_test.cpp LIBS spoofguard::verify)
target_compile_definitions(verify_sim_tool_test PRIVATE SPOOFGUARD_SIM="$<TARGET_FILE:spoofguard-sim>")
add_dependencies(verify_sim_tool_test spoofguard-sim)

spoofguard_add_test(verify_gains_record_test SOURCES gains_record_test.cpp LIBS spoofguard::verify)

spoofguard_add_test(verify_lmi_test SOURCES lmi_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_negative_definite_test SOURCES negative_definite_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_assumption3_test SOURCES assumption3_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_checks_test SOURCES structure_check_test.cpp detectability_test.cpp alpha_check_test.cpp error_simulation_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_report_test SOURCES verification_report_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_identifiability_test SOURCES identifiability_test.cpp LIBS spoofguard::verify)

spoofguard_add_test(verify_tool_test SOURCES verify_tool_test.cpp LIBS spoofguard::verify)
target_compile_definitions(verify_tool_test PRIVATE SPOOFGUARD_VERIFY="$<TARGET_FILE:spoofguard-verify>")
add_dependencies(verify_tool_test spoofguard-verify)
spoofguard_add_test(verify_disturbance_simulation_test SOURCES disturbance_simulation_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_campaign_test SOURCES campaign_test.cpp LIBS spoofguard::verify nlohmann_json::nlohmann_json)
target_compile_definitions(verify_campaign_test PRIVATE SPOOFGUARD_SIM="$<TARGET_FILE:spoofguard-sim>")
add_dependencies(verify_campaign_test spoofguard-sim)
spoofguard_add_test(verify_calibration_test SOURCES calibration_test.cpp LIBS spoofguard::verify)
