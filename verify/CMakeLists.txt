# verify: the checks of Theorem 2 and Assumption 3, gains records, the simulator.
add_library(spoofguard_verify
  src/lmi.cpp
  src/negative_definite.cpp
  src/cholmod_cholesky.cpp
  src/multiplier_search.cpp
  src/assumption3.cpp
  src/structure_check.cpp
  src/detectability.cpp
  src/alpha_check.cpp
  src/error_simulation.cpp
  src/identifiability.cpp
  src/verification.cpp
  src/verification_report.cpp
  src/atomic_write.cpp
  src/gains_record.cpp
  src/simulation.cpp
  src/chi_square_detector.cpp
  src/campaign.cpp
  src/campaign_figures.cpp
  src/calibration.cpp
  src/printed_attack_update.cpp
  src/trajectory_writer.cpp
  src/figures.cpp
)
add_library(spoofguard::verify ALIAS spoofguard_verify)
target_compile_features(spoofguard_verify PUBLIC cxx_std_17)
target_include_directories(spoofguard_verify PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(spoofguard_verify
  PUBLIC spoofguard::models spoofguard::runtime Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json NLopt::nlopt CHOLMOD::CHOLMOD)
spoofguard_warnings(spoofguard_verify)

# Command-line conventions shared by every spoofguard tool (header-only).
add_library(spoofguard_tool_support INTERFACE)
add_library(spoofguard::tool_support ALIAS spoofguard_tool_support)
target_include_directories(spoofguard_tool_support INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/tools/include>)
target_link_libraries(spoofguard_tool_support INTERFACE CLI11::CLI11)

add_executable(spoofguard-sim tools/sim_main.cpp tools/sim_campaign.cpp)
# --compiled-gains: the generated gain headers (synth/CMakeLists.txt defines the targets) compiled
# in; their records beside them name the model SHA-256 each header was generated from.
target_link_libraries(spoofguard-sim PRIVATE spoofguard::verify spoofguard::tool_support
  spoofguard::paper_gains spoofguard::heading_gains nlohmann_json::nlohmann_json)
target_compile_definitions(spoofguard-sim PRIVATE
  SPOOFGUARD_PAPER_GAINS_RECORD="$<TARGET_PROPERTY:spoofguard_paper_gains,SPOOFGUARD_GAINS_RECORD>"
  SPOOFGUARD_HEADING_GAINS_RECORD="$<TARGET_PROPERTY:spoofguard_heading_gains,SPOOFGUARD_GAINS_RECORD>")
spoofguard_warnings(spoofguard-sim)

add_executable(spoofguard-verify tools/verify_main.cpp)
target_link_libraries(spoofguard-verify PRIVATE spoofguard::verify spoofguard::tool_support)
spoofguard_warnings(spoofguard-verify)
