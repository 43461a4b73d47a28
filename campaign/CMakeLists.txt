# campaign: randomized campaigns over the simulator, shards and merge, alarm calibration, figures.
add_library(spoofguard_campaign
  src/campaign.cpp
  src/calibration.cpp
  src/campaign_figures.cpp
)
add_library(spoofguard::campaign ALIAS spoofguard_campaign)
target_compile_features(spoofguard_campaign PUBLIC cxx_std_17)
target_include_directories(spoofguard_campaign PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(spoofguard_campaign
  PUBLIC spoofguard::sim spoofguard::models spoofguard::common
  PRIVATE nlohmann_json::nlohmann_json)
spoofguard_warnings(spoofguard_campaign)
