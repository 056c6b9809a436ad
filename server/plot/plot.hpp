#pragma once
// Pictures for the CLI: PNG files drawn by gnuplot (Debian's gnuplot-nox), fed a script with the
// data inline. Nothing here is needed by the simulation; a missing gnuplot only costs the picture.

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hexapod::plot {

struct Series {
  std::string title;
  std::vector<double> x, y;
  std::string style = "lines";  ///< a gnuplot style: "lines", "points", "linespoints", ...
};

/// One panel of a figure: its own axes and any number of series.
struct Panel {
  std::string title, xlabel, ylabel;
  std::vector<Series> series;
  bool log_y = false;
  std::optional<std::pair<double, double>> y_range;  ///< fixed [low, high]; autoscale if unset
};

/// Panels stacked vertically in one PNG.
void WriteLinePlots(const std::string& png_path, const std::string& title,
                    const std::vector<Panel>& panels, int width = 900, int panel_height = 320);

/// z over a regular grid: z[iy * x.size() + ix]; NaN cells are left blank.
struct HeatMap {
  std::string title, xlabel, ylabel, zlabel;
  std::vector<double> x, y, z;
  bool log_z = false;  ///< logarithmic colour scale (for errors spanning decades)
};
void WriteHeatMap(const std::string& png_path, const HeatMap& map, int width = 900,
                  int height = 760);

/// Runs a complete gnuplot script; throws std::runtime_error with gnuplot's exit status, or
/// naming the package to install when gnuplot is missing.
void RunGnuplot(const std::string& script);

/// Quotes text for a gnuplot single-quoted string.
std::string Quote(const std::string& text);

}  // namespace hexapod::plot
