#include "server/plot/plot.hpp"

#include <sys/wait.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hexapod::plot {
namespace {

void AppendNumber(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "NaN";
    return;
  }
  char buf[32];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// A named inline data block ($name << EOD ... EOD) of x y rows.
void AppendBlock(std::string& out, const std::string& name, const Series& s) {
  out += "$" + name + " << EOD\n";
  for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    AppendNumber(out, s.x[i]);
    out += ' ';
    AppendNumber(out, s.y[i]);
    out += '\n';
  }
  out += "EOD\n";
}

std::string Header(const std::string& png_path, int width, int height) {
  return "set terminal pngcairo size " + std::to_string(width) + "," + std::to_string(height) +
         " font 'DejaVu Sans,10' noenhanced\nset output " + Quote(png_path) +
         "\nset grid\nset key outside right top\n";
}

}  // namespace

std::string Quote(const std::string& text) {
  std::string q = "'";
  for (char c : text) {
    if (c == '\'') {
      q += "''";
    } else if (c != '\n') {
      q += c;
    }
  }
  return q + "'";
}

void RunGnuplot(const std::string& script) {
  // gnuplot writes a plot whose output file it could not open to stdout: discard that, keep
  // its messages on stderr.
  std::FILE* pipe = popen("gnuplot >/dev/null", "w");
  if (pipe == nullptr) throw std::runtime_error("cannot start gnuplot");
  std::fwrite(script.data(), 1, script.size(), pipe);
  const int status = pclose(pipe);
  if (status == -1 || !WIFEXITED(status)) throw std::runtime_error("gnuplot did not finish");
  if (WEXITSTATUS(status) == 127) {
    throw std::runtime_error("pictures need gnuplot: apt-get install gnuplot-nox");
  }
  if (WEXITSTATUS(status) != 0) {
    throw std::runtime_error("gnuplot failed with status " + std::to_string(WEXITSTATUS(status)));
  }
}

void WriteLinePlots(const std::string& png_path, const std::string& title,
                    const std::vector<Panel>& panels, int width, int panel_height) {
  const int n = static_cast<int>(panels.size());
  std::string s = Header(png_path, width, panel_height * n + 40);
  for (int p = 0; p < n; ++p) {
    for (std::size_t k = 0; k < panels[p].series.size(); ++k) {
      AppendBlock(s, "d" + std::to_string(p) + "_" + std::to_string(k), panels[p].series[k]);
    }
  }
  s += "set multiplot layout " + std::to_string(n) + ",1 title " + Quote(title) + "\n";
  for (int p = 0; p < n; ++p) {
    const Panel& panel = panels[p];
    s += "set title " + Quote(panel.title) + "\nset xlabel " + Quote(panel.xlabel) +
         "\nset ylabel " + Quote(panel.ylabel) + "\n";
    s += panel.log_y ? "set logscale y\n" : "unset logscale y\n";
    if (panel.y_range) {
      s += "set yrange [" + std::to_string(panel.y_range->first) + ":" +
           std::to_string(panel.y_range->second) + "]\n";
    } else {
      s += "set autoscale y\n";
    }
    s += "plot ";
    for (std::size_t k = 0; k < panel.series.size(); ++k) {
      if (k) s += ", ";
      s += "$d" + std::to_string(p) + "_" + std::to_string(k) + " using 1:2 with " +
           panel.series[k].style + " lw 1.5 title " + Quote(panel.series[k].title);
    }
    s += "\n";
  }
  s += "unset multiplot\n";
  RunGnuplot(s);
}

void WriteHeatMap(const std::string& png_path, const HeatMap& map, int width, int height) {
  const std::size_t nx = map.x.size();
  const std::size_t ny = map.y.size();
  if (nx == 0 || ny == 0 || map.z.size() != nx * ny) {
    throw std::invalid_argument("heat map: z must hold x.size() * y.size() values");
  }
  std::string s = Header(png_path, width, height);
  s += "$grid << EOD\n";
  for (std::size_t iy = 0; iy < ny; ++iy) {
    for (std::size_t ix = 0; ix < nx; ++ix) {
      AppendNumber(s, map.x[ix]);
      s += ' ';
      AppendNumber(s, map.y[iy]);
      s += ' ';
      AppendNumber(s, map.z[iy * nx + ix]);
      s += '\n';
    }
    s += '\n';
  }
  s += "EOD\n";
  s += "set title " + Quote(map.title) + "\nset xlabel " + Quote(map.xlabel) + "\nset ylabel " +
       Quote(map.ylabel) + "\nset cblabel " + Quote(map.zlabel) + "\n";
  s += "set view map\nset size square\nset palette rgb 33,13,10\nunset key\nset grid front\n";
  if (map.log_z) s += "set logscale cb\nset format cb '%.0e'\n";
  s += "set xrange [" + std::to_string(map.x.front()) + ":" + std::to_string(map.x.back()) +
       "]\nset yrange [" + std::to_string(map.y.front()) + ":" + std::to_string(map.y.back()) +
       "]\n";
  s += "plot $grid using 1:2:3 with image\n";
  RunGnuplot(s);
}

}  // namespace hexapod::plot
