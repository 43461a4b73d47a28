# Tests for verify/: each check, the certificate, the report.
spoofguard_add_test(verify_lmi_test SOURCES lmi_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_negative_definite_test SOURCES negative_definite_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_assumption3_test SOURCES assumption3_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_checks_test SOURCES structure_check_test.cpp detectability_test.cpp alpha_check_test.cpp error_simulation_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_report_test SOURCES verification_report_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_identifiability_test SOURCES identifiability_test.cpp LIBS spoofguard::verify)
spoofguard_add_test(verify_realizable_test SOURCES realizable_test.cpp LIBS spoofguard::verify synth_test_support)
spoofguard_add_test(verify_barrier_sdp_test SOURCES barrier_sdp_test.cpp LIBS spoofguard::verify)
