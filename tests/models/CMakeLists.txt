# Tests for models/: model files, augmented system, observer matrices, plant, scenarios.
spoofguard_add_test(models_model_file_test SOURCES model_file_test.cpp LIBS spoofguard::models)
spoofguard_add_test(models_augmented_system_test SOURCES augmented_system_test.cpp LIBS spoofguard::models)
spoofguard_add_test(models_observer_matrices_test SOURCES observer_matrices_test.cpp LIBS spoofguard::models)
spoofguard_add_test(models_plant_test SOURCES plant_test.cpp LIBS spoofguard::models)
spoofguard_add_test(models_scenario_file_test SOURCES scenario_file_test.cpp LIBS spoofguard::models)
spoofguard_add_test(models_campaign_file_test SOURCES campaign_file_test.cpp LIBS spoofguard::models tomlplusplus::tomlplusplus)
spoofguard_add_test(models_gains_record_test SOURCES gains_record_test.cpp LIBS spoofguard::models)

