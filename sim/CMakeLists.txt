# sim: the closed loop that drives runtime::ControlLoop, its disturbances, the chi-square anchor,
# trajectory files and figures.
add_library(spoofguard_sim
  src/simulation.cpp
  src/disturbances.cpp
  src/chi_square_detector.cpp
  src/trajectory_writer.cpp
  src/figures.cpp
)
add_library(spoofguard::sim ALIAS spoofguard_sim)
target_compile_features(spoofguard_sim PUBLIC cxx_std_17)
target_include_directories(spoofguard_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(spoofguard_sim
  PUBLIC spoofguard::models spoofguard::runtime spoofguard::common Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
spoofguard_warnings(spoofguard_sim)
