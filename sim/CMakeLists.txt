# sim: the closed loop that drives runtime::ControlLoop, its disturbances, the chi-square anchor,
# trajectory files and figures.
spoofguard_add_area(sim
  SOURCES
  src/simulation.cpp
  src/disturbances.cpp
  src/chi_square_detector.cpp
  src/trajectory_writer.cpp
  src/figures.cpp
  PUBLIC spoofguard::models spoofguard::runtime spoofguard::common Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json
)
