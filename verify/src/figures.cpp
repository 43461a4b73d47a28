#include <cstdlib>
#include <sstream>

#include "spoofguard/verify/atomic_write.hpp"
#include "spoofguard/verify/simulation_output.hpp"

namespace spoofguard::verify {

namespace {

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
  const std::string trajectory = (dir / "trajectory.csv").string();
  const std::string path = (dir / "path.csv").string();
  std::ostringstream s;
  s << "set datafile separator ','\n"
    << "set terminal pngcairo size 1100,800 enhanced font 'Sans,11'\n"
    // Fig. 2 / Fig. 3: the path, the true trajectory and the (spoofed) measured positions.
    << "set output '" << (dir / "path.png").string() << "'\n"
    << "set title '" << title << ": path following (Fig. 2/3)' noenhanced\n"
    << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\nset grid\nset key outside bottom center horizontal\n"
    << "plot '" << path << "' using 1:2 skip 1 with lines lw 2 lc rgb 'black' title 'path', \\\n"
    << "     '" << trajectory << "' using " << col("y1") << ":" << col("y2")
    << " skip 1 with lines dt 2 lw 1.5 lc rgb 'red' title 'measured position (y1, y2)' noenhanced, \\\n"
    << "     '" << trajectory << "' using " << col("x_hat") << ":" << col("y_hat")
    << " skip 1 with lines dt 3 lw 1.5 lc rgb 'dark-green' title 'estimated position' noenhanced, \\\n"
    << "     '" << trajectory << "' using " << col("x") << ":" << col("y")
    << " skip 1 with lines lw 2 lc rgb 'blue' title 'true trajectory'\n"
    << "unset output\nset size noratio\n";
  // Fig. 4: true and estimated attack magnitude per channel.
  const int channels = attack_channels(result);
  s << "set terminal pngcairo size 1100," << 300 * channels + 100 << " enhanced font 'Sans,11'\n"
    << "set output '" << (dir / "attack.png").string() << "'\n"
    << "set multiplot layout " << channels << ",1 title '" << title
    << ": sensor attack and its estimate (Fig. 4)' noenhanced\n"
    << "set key inside top left\nset xlabel 't [s]'\n";
  for (int i = 1; i <= channels; ++i) {
    const std::string channel = std::to_string(i);
    s << "set title 'channel " << channel << "'\nset ylabel '{/Symbol q}_" << channel << " [m]'\n"
      << "plot '" << trajectory << "' using " << col("t") << ":" << col("theta" + channel)
      << " skip 1 with lines lw 2 lc rgb 'black' title 'true {/Symbol q}_" << channel << "', \\\n"
      << "     '" << trajectory << "' using " << col("t") << ":" << col("theta" + channel + "_hat")
      << " skip 1 with lines dt 2 lw 2 lc rgb 'blue' title 'estimate'\n";
  }
  s << "unset multiplot\nunset output\n";
  return s.str();
}

}  // namespace

FigureOutcome draw_figures(const SimulationResult& result, const std::filesystem::path& dir,
                           const std::string& title) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    return {false, "gnuplot not found on PATH (Debian package gnuplot-nox); CSV and metrics are written"};
  }
  std::string path_csv = "x,y\n";
  for (std::size_t i = 0; i < result.path_x.size(); ++i) {
    path_csv += std::to_string(result.path_x[i]) + "," + std::to_string(result.path_y[i]) + "\n";
  }
  write_file_atomically(dir / "path.csv", path_csv);
  const std::filesystem::path script = dir / "figures.gp";
  write_file_atomically(script, gnuplot_script(result, dir, title));
  const std::string command = "gnuplot '" + script.string() + "' 2>'" + (dir / "gnuplot.log").string() + "'";
  if (std::system(command.c_str()) != 0) {
    return {false, "gnuplot failed; see " + (dir / "gnuplot.log").string()};
  }
  std::filesystem::remove(dir / "gnuplot.log");
  return {true, ""};
}

}  // namespace spoofguard::verify
