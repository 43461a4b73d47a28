#pragma once
// summary.png and noise_sweep.png of a campaign folder (docs/robustness.md).
#include <filesystem>
#include <string>
#include <vector>

#include "spoofguard/campaign/campaign.hpp"
#include "spoofguard/sim/simulation_output.hpp"

namespace spoofguard::campaign {

/// Draws the figures from dir/runs.csv (already written) with gnuplot; without gnuplot, or when it
/// fails, leaves no figure behind and says why. Figures of an earlier run are removed first.
sim::FigureOutcome draw_campaign_figures(const std::vector<RunRecord>& records, const std::filesystem::path& dir,
                                    const std::string& title);
void remove_campaign_figures(const std::filesystem::path& dir);

}  // namespace spoofguard::campaign
