# models: model, scenario and campaign files, gains records, the plant, the augmented system
# (10)-(12), and the one Model -> runtime::Gains mapping.
add_library(spoofguard_models
  src/toml_reader.cpp
  src/model_file.cpp
  src/augmented_system.cpp
  src/observer_matrices.cpp
  src/scenario_file.cpp
  src/campaign_file.cpp
  src/plant.cpp
  src/model_name.cpp
  src/gains_record.cpp
  src/printed_attack_update.cpp
)
add_library(spoofguard::models ALIAS spoofguard_models)
target_compile_features(spoofguard_models PUBLIC cxx_std_17)
target_include_directories(spoofguard_models PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(spoofguard_models
  PUBLIC spoofguard::common spoofguard::runtime Eigen3::Eigen
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
spoofguard_warnings(spoofguard_models)
