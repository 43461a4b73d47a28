# campaign: randomized campaigns over the simulator, shards and merge, alarm calibration, figures.
spoofguard_add_area(campaign
  SOURCES
  src/campaign.cpp
  src/calibration.cpp
  src/campaign_figures.cpp
  PUBLIC spoofguard::sim spoofguard::models spoofguard::common
  PRIVATE nlohmann_json::nlohmann_json
)
