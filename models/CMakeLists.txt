# models: model, scenario and campaign files, gains records, the plant, the augmented system
# (10)-(12), and the one Model -> runtime::Gains mapping.
spoofguard_add_area(models
  SOURCES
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
  PUBLIC spoofguard::common spoofguard::runtime Eigen3::Eigen
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
)
