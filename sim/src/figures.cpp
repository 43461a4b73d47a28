#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

#include "spoofguard/common/gnuplot.hpp"
#include "spoofguard/common/atomic_write.hpp"
#include "spoofguard/sim/simulation_output.hpp"

namespace spoofguard::sim {

namespace {

const auto& quoted = common::gnuplot_quoted;

/// gnuplot column number (1-based) of a trajectory column.
int column_number(const SimulationResult& result, const std::string& name) {
  for (std::size_t i = 0; i < result.column_names.size(); ++i) {
    if (result.column_names[i] == name) return static_cast<int>(i) + 1;
  }
  return 0;
}

int attack_channels(const SimulationResult& result) {
  int channels = 0;
  while (column_number(result, "theta" + std::to_string(channels + 1)) > 0) ++channels;
  return channels;
}

std::string gnuplot_script(const SimulationResult& result, const std::filesystem::path& dir,
                           const std::string& title) {
  const auto col = [&](const std::string& name) { return std::to_string(column_number(result, name)); };
  const std::string trajectory = quoted((dir / "trajectory.csv").string());
  const std::string path = quoted((dir / "path.csv").string());
  std::ostringstream s;
  s << "set datafile separator ','\n"
    << "set terminal pngcairo size 1100,800 enhanced font 'Sans,11'\n"
    // Fig. 2 / Fig. 3: the path, the true trajectory and the (spoofed) measured positions.
    << "set output " << quoted((dir / "path.png").string()) << "\n"
    << "set title " << quoted(title + ": path following (Fig. 2/3)") << " noenhanced\n"
    << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\nset grid\nset key outside bottom center horizontal\n"
    << "plot " << path << " using 1:2 skip 1 with lines lw 2 lc rgb 'black' title 'path', \\\n"
    << "     " << trajectory << " using " << col("y1") << ":" << col("y2")
    << " skip 1 with lines dt 2 lw 1.5 lc rgb 'red' title 'measured position (y1, y2)' noenhanced, \\\n"
    << "     " << trajectory << " using " << col("x_hat") << ":" << col("y_hat")
    << " skip 1 with lines dt 3 lw 1.5 lc rgb 'dark-green' title 'estimated position' noenhanced, \\\n"
    << "     " << trajectory << " using " << col("x") << ":" << col("y")
    << " skip 1 with lines lw 2 lc rgb 'blue' title 'true trajectory'\n"
    << "unset output\nset size noratio\n";
  // Fig. 4: true and estimated attack magnitude per channel.
  const int channels = attack_channels(result);
  s << "set terminal pngcairo size 1100," << 300 * channels + 100 << " enhanced font 'Sans,11'\n"
    << "set output " << quoted((dir / "attack.png").string()) << "\n"
    << "set multiplot layout " << channels << ",1 title "
    << quoted(title + ": sensor attack and its estimate (Fig. 4)") << " noenhanced\n"
    << "set key inside top left\nset xlabel 't [s]'\n";
  for (int i = 1; i <= channels; ++i) {
    const std::string channel = std::to_string(i);
    s << "set title 'channel " << channel << "'\nset ylabel '{/Symbol q}_" << channel << " [m]'\n"
      << "plot " << trajectory << " using " << col("t") << ":" << col("theta" + channel)
      << " skip 1 with lines lw 2 lc rgb 'black' title 'true {/Symbol q}_" << channel << "', \\\n"
      << "     " << trajectory << " using " << col("t") << ":" << col("theta" + channel + "_hat")
      << " skip 1 with lines dt 2 lw 2 lc rgb 'blue' title 'estimate'\n";
  }
  s << "unset multiplot\nunset output\n";
  return s.str();
}

}  // namespace

void remove_figures(const std::filesystem::path& dir) {
  std::error_code ignored;
  for (const char* name : {"path.png", "attack.png", "path.csv", "figures.gp", "gnuplot.log"}) {
    std::filesystem::remove(dir / name, ignored);
  }
}

FigureOutcome draw_figures(const SimulationResult& result, const std::filesystem::path& dir,
                           const std::string& title) {
  // Figures of an earlier run into the same folder must not survive next to a new CSV.
  remove_figures(dir);
  // "out_dir": the key every tool translates to its output flag (dir is the output directory).
  common::write_file_atomically(dir / "path.csv", path_csv(result), "out_dir");
  const std::filesystem::path script = dir / "figures.gp";
  common::write_file_atomically(script, gnuplot_script(result, dir, title), "out_dir");
  const std::string failure = common::render(script, dir, remove_figures, "CSV and metrics");
  return {failure.empty(), failure};
}

}  // namespace spoofguard::sim
