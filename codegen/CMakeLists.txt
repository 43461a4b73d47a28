# codegen: the generated gain header and the JSON gains record (no solver library).
add_library(spoofguard_codegen
  src/emitter.cpp
)
add_library(spoofguard::codegen ALIAS spoofguard_codegen)
target_compile_features(spoofguard_codegen PUBLIC cxx_std_17)
target_include_directories(spoofguard_codegen PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(spoofguard_codegen
  PUBLIC spoofguard::models spoofguard::common Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(spoofguard_codegen PRIVATE SPOOFGUARD_VERSION="${PROJECT_VERSION}")
spoofguard_warnings(spoofguard_codegen)
