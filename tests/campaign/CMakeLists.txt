# Tests for campaign/: campaigns, shards and merge, calibration.
spoofguard_add_test(campaign_campaign_test SOURCES campaign_test.cpp LIBS spoofguard::campaign nlohmann_json::nlohmann_json)
target_compile_definitions(campaign_campaign_test PRIVATE SPOOFGUARD_SIM="$<TARGET_FILE:spoofguard-sim>")
add_dependencies(campaign_campaign_test spoofguard-sim)
spoofguard_add_test(campaign_calibration_test SOURCES calibration_test.cpp LIBS spoofguard::campaign)
spoofguard_add_test(campaign_conformal_test SOURCES conformal_test.cpp LIBS spoofguard::campaign)
