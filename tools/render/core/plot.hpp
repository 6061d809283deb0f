#pragma once
/// Plots (Cairo, PNG or SVG): lines, points with error bars, and bars, on linear axes
/// with ticks, labels, a title and a legend.
#include <optional>
#include <string>
#include <vector>

#include "tools/render/core/picture.hpp"

namespace swarm::render {

struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  /// Error bar half-heights (empty: none), one per point.
  std::vector<double> error;
  Rgb colour{0.12, 0.47, 0.71};
  enum class Style { kLine, kPoints, kLinePoints, kBars };
  Style style = Style::kLine;
  /// Dashed line (a reference, e.g. the paper's values).
  bool dashed = false;
};

struct PlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  /// Axis ranges; none: from the data (y from 0 when all values are positive).
  std::optional<std::pair<double, double>> x_range;
  std::optional<std::pair<double, double>> y_range;
  /// Without y_range: the y axis starts at 0 when every value is positive.
  bool y_from_zero = true;
  int width = 800;
  int height = 500;
};

/// Draws the plot into `cr` at (0, 0), spec.width x spec.height pixels.
/// @throws std::invalid_argument if a series' x, y and error sizes differ or no series has
/// a point.
void draw_plot(cairo_t* cr, const PlotSpec& spec);

/// Writes the plot to `path` (.png or .svg).
/// @throws std::invalid_argument as draw_plot, or for a name not .png / .svg;
/// std::runtime_error if the file cannot be written.
void write_plot(const std::string& path, const PlotSpec& spec);
/// Several plots side by side in one picture.
void write_plots(const std::string& path, const std::vector<PlotSpec>& panels);

/// Ticks at 1, 2 or 5 times a power of ten covering [lo, hi], about `count` of them.
std::vector<double> nice_ticks(double lo, double hi, int count);

}  // namespace swarm::render
