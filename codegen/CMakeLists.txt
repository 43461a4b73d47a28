# codegen: the generated gain header and the JSON gains record (no solver library).
spoofguard_add_area(codegen
  SOURCES
  src/emitter.cpp
  PUBLIC spoofguard::models spoofguard::common Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json
)
target_compile_definitions(spoofguard_codegen PRIVATE SPOOFGUARD_VERSION="${PROJECT_VERSION}")
