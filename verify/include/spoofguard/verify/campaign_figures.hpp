#pragma once
// summary.png and noise_sweep.png of a campaign folder (docs/robustness.md).
#include <filesystem>
#include <string>
#include <vector>

#include "spoofguard/verify/campaign.hpp"
#include "spoofguard/verify/simulation_output.hpp"

namespace spoofguard::verify {

/// Draws the figures from dir/runs.csv (already written) with gnuplot; without gnuplot, or when it
/// fails, leaves no figure behind and says why. Figures of an earlier run are removed first.
FigureOutcome draw_campaign_figures(const std::vector<RunRecord>& records, const std::filesystem::path& dir,
                                    const std::string& title);
void remove_campaign_figures(const std::filesystem::path& dir);

}  // namespace spoofguard::verify
