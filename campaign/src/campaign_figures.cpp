// The figures of a campaign (docs/robustness.md): summary.png (distributions of the attack-estimate
// error, the path error and the detection delay, per attack family) and noise_sweep.png
// (rmse_theta against the noise level, one series per Q choice), drawn by gnuplot from runs.csv.
#include "spoofguard/campaign/campaign_figures.hpp"

#include <algorithm>
#include <sstream>
#include <system_error>

#include "spoofguard/common/atomic_write.hpp"
#include "spoofguard/common/gnuplot.hpp"
#include "spoofguard/common/number_text.hpp"

namespace spoofguard::campaign {

using common::text::exact;

namespace {

using common::gnuplot_quoted;

// 1-based columns of runs.csv (campaign.cpp writes them in this order).
constexpr int kKindColumn = 4, kQColumn = 5, kNoiseColumn = 6, kRmseThetaColumn = 19;


std::vector<std::string> family_names(const std::vector<RunRecord>& records) {
  std::vector<std::string> names;
  for (const RunRecord& r : records) {
    if (std::find(names.begin(), names.end(), r.setup.family) == names.end()) names.push_back(r.setup.family);
  }
  std::sort(names.begin(), names.end());
  return names;
}

using Metric = std::optional<double> (*)(const RunRecord&);

/// Counts per family in 25 equal bins from 0 to the largest value (gnuplot's own binning of CSV
/// columns with missing cells is unreliable): one data block per family, "bin centre, count".
std::string histogram_blocks(const std::vector<RunRecord>& records, const std::vector<std::string>& families, Metric metric) {
  constexpr int kBins = 25;
  double largest = 0;
  for (const RunRecord& r : records) {
    if (const auto value = metric(r)) largest = std::max(largest, *value);
  }
  const double width = largest > 0 ? largest / kBins : 1.0;
  std::string out;
  for (const std::string& family : families) {
    std::vector<int> counts(kBins, 0);
    for (const RunRecord& r : records) {
      const auto value = metric(r);
      if (r.setup.family != family || !value) continue;
      counts[static_cast<std::size_t>(std::clamp(static_cast<int>(*value / width), 0, kBins - 1))] += 1;
    }
    for (int b = 0; b < kBins; ++b) out += exact((b + 0.5) * width) + " " + std::to_string(counts[static_cast<std::size_t>(b)]) + "\n";
    out += "\n\n";  // a gnuplot data block per family (plot ... index i)
  }
  return out;
}

/// One histogram panel: a step line per family, blocks [first, first + families) of the data file.
void histogram(std::ostringstream& s, const std::string& data, const std::vector<std::string>& families, std::size_t first,
               const std::string& title, const std::string& xlabel) {
  s << "set title " << common::gnuplot_quoted(title) << " noenhanced\nset xlabel " << common::gnuplot_quoted(xlabel)
    << " noenhanced\nset ylabel 'runs'\nplot ";
  for (std::size_t i = 0; i < families.size(); ++i) {
    s << (i ? ", \\\n     " : "") << data << " index " << first + i << " using 1:2 with histeps lw 2 title "
      << common::gnuplot_quoted(families[i]) << " noenhanced";
  }
  s << "\n";
}

const Metric kPanels[] = {
    [](const RunRecord& r) { return std::optional<double>(r.rmse_theta); },
    [](const RunRecord& r) { return r.setup.attack_start ? std::optional<double>(r.max_abs_d_after_onset) : std::nullopt; },
    [](const RunRecord& r) { return r.first_false_alarm_s ? std::nullopt : r.alarm_delay_s; },
};

std::string histogram_data(const std::vector<RunRecord>& records) {
  const std::vector<std::string> families = family_names(records);
  std::string out;
  for (Metric metric : kPanels) out += histogram_blocks(records, families, metric);
  return out;
}

std::string script(const std::vector<RunRecord>& records, const std::filesystem::path& dir, const std::string& title) {
  const std::string runs = common::gnuplot_quoted((dir / "runs.csv").string());
  const std::string data = common::gnuplot_quoted((dir / "summary_histograms.dat").string());
  const std::vector<std::string> families = family_names(records);
  std::ostringstream s;
  s.imbue(std::locale::classic());  // a global locale would group the digits of the integers written
  s << "set datafile separator ','\nset grid\nset key top right\n"
    << "set terminal pngcairo size 1500,500 enhanced font 'Sans,10'\n"
    << "set output " << common::gnuplot_quoted((dir / "summary.png").string()) << "\n"
    << "set multiplot layout 1,3 title " << common::gnuplot_quoted(title + ": " + std::to_string(records.size()) + " runs")
    << " noenhanced\nset datafile separator whitespace\n";
  histogram(s, data, families, 0, "attack-estimate error (all runs)", "rmse_theta [m] (RMS of |theta - theta^|)");
  histogram(s, data, families, families.size(), "path error after the onset (attacked runs)", "max |d| after onset [m]");
  histogram(s, data, families, 2 * families.size(), "detection delay (detected runs, no alarm before the onset)",
            "alarm_delay_s [s]");
  s << "unset multiplot\nunset output\nset datafile separator ','\n";

  // rmse_theta against noise: the attack-free runs when there are any (theta^ is then pure error).
  const bool has_attack_free = std::any_of(records.begin(), records.end(), [](const RunRecord& r) { return !r.setup.attack_start; });
  std::vector<double> qs;
  for (const RunRecord& r : records) {
    if (std::find(qs.begin(), qs.end(), r.setup.q) == qs.end()) qs.push_back(r.setup.q);
  }
  std::sort(qs.begin(), qs.end());
  s << "set terminal pngcairo size 900,600 enhanced font 'Sans,10'\n"
    << "set output " << common::gnuplot_quoted((dir / "noise_sweep.png").string()) << "\n"
    << "set title " << common::gnuplot_quoted(title + ": rmse_theta against noise level" + (has_attack_free ? " (attack-free runs)" : ""))
    << " noenhanced\nset xlabel 'measurement noise std [m]'\nset ylabel 'rmse_theta [m]' noenhanced\nset key top left\nplot ";
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const std::string label = "Q = " + common::text::number(qs[i], 6) + " I";
    s << (i ? ", \\\n     " : "") << runs << " using ((column(" << kQColumn << ") == " << exact(qs[i]);
    if (has_attack_free) s << " && strcol(" << kKindColumn << ") eq 'none'";
    s << ") ? column(" << kNoiseColumn << ") : NaN):" << kRmseThetaColumn << " skip 1 with points pt 7 ps 0.6 title "
      << common::gnuplot_quoted(qs[i] > 0 ? label : "Q of the gains record");
  }
  s << "\nunset output\n";
  return s.str();
}

}  // namespace

void remove_campaign_figures(const std::filesystem::path& dir) {
  std::error_code ignored;
  for (const char* name : {"summary.png", "noise_sweep.png", "campaign_figures.gp", "summary_histograms.dat", "gnuplot.log"}) {
    std::filesystem::remove(dir / name, ignored);
  }
}

sim::FigureOutcome draw_campaign_figures(const std::vector<RunRecord>& records, const std::filesystem::path& dir,
                                    const std::string& title) {
  remove_campaign_figures(dir);
  // "out_dir": the key every tool translates to its output flag (dir is the output directory).
  common::write_file_atomically(dir / "summary_histograms.dat", histogram_data(records), "out_dir");
  const std::filesystem::path gp = dir / "campaign_figures.gp";
  common::write_file_atomically(gp, script(records, dir, title), "out_dir");
  const std::string failure = common::render(gp, dir, remove_campaign_figures, "runs.csv and summary.json");
  return {failure.empty(), failure};
}

}  // namespace spoofguard::campaign
