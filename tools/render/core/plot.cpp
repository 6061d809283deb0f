#include "tools/render/core/plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "tools/render/core/drawing.hpp"

namespace swarm::render {
namespace {

std::string tick_text(double v, double step) {
  if (std::abs(v) < 1e-9 * step) v = 0.0;  // not "-0"
  char text[32];
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

struct Axes {
  double x0, x1, y0, y1;  // data range
  double left, right, top, bottom;  // pixels
  Vec2 at(double x, double y) const {
    return Vec2(left + (x - x0) / (x1 - x0) * (right - left), bottom - (y - y0) / (y1 - y0) * (bottom - top));
  }
};

std::pair<double, double> data_range(const PlotSpec& spec, bool y) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const auto& s : spec.series) {
    const auto& values = y ? s.y : s.x;
    for (std::size_t i = 0; i < values.size(); ++i) {
      const double e = y && !s.error.empty() ? s.error[i] : 0.0;
      lo = std::min(lo, values[i] - e);
      hi = std::max(hi, values[i] + e);
    }
    if (y && s.style == Series::Style::kBars) lo = std::min(lo, 0.0);
  }
  if (y && spec.y_from_zero && lo > 0.0) lo = 0.0;
  if (y && !spec.y_from_zero) lo -= 0.05 * (hi - lo);
  if (hi - lo < 1e-12) hi = lo + 1.0;
  if (y) {
    hi += 0.05 * (hi - lo);
  } else {
    // Points at the ends are drawn whole.
    const double pad = 0.05 * (hi - lo);
    lo -= pad;
    hi += pad;
  }
  return {lo, hi};
}

void draw_series(cairo_t* cr, const Axes& axes, const Series& s, double bar_px) {
  set_colour(cr, s.colour);
  cairo_set_line_width(cr, 2.0);
  const double dashes[] = {6.0, 4.0};
  cairo_set_dash(cr, dashes, s.dashed ? 2 : 0, 0.0);
  if (s.style == Series::Style::kBars) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const Vec2 top = axes.at(s.x[i], s.y[i]);
      const Vec2 base = axes.at(s.x[i], std::max(axes.y0, 0.0));
      cairo_rectangle(cr, top.x() - bar_px / 2.0, top.y(), bar_px, base.y() - top.y());
    }
    cairo_fill(cr);
    return;
  }
  if (s.style != Series::Style::kPoints) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const Vec2 p = axes.at(s.x[i], s.y[i]);
      if (i == 0) {
        cairo_move_to(cr, p.x(), p.y());
      } else {
        cairo_line_to(cr, p.x(), p.y());
      }
    }
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0.0);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const Vec2 p = axes.at(s.x[i], s.y[i]);
    if (!s.error.empty()) {
      const Vec2 lo = axes.at(s.x[i], s.y[i] - s.error[i]);
      const Vec2 hi = axes.at(s.x[i], s.y[i] + s.error[i]);
      cairo_set_line_width(cr, 1.5);
      line(cr, lo, hi);
      line(cr, lo - Vec2(5.0, 0.0), lo + Vec2(5.0, 0.0));
      line(cr, hi - Vec2(5.0, 0.0), hi + Vec2(5.0, 0.0));
      cairo_stroke(cr);
    }
    if (s.style != Series::Style::kLine) {
      cairo_new_sub_path(cr);
      cairo_arc(cr, p.x(), p.y(), 4.0, 0.0, 2.0 * std::numbers::pi);
      cairo_fill(cr);
    }
  }
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int count) {
  if (!(hi > lo) || !std::isfinite(hi - lo) || count < 1) return {lo};
  const double raw = (hi - lo) / count;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  double step = decade;
  for (double f : {1.0, 2.0, 5.0, 10.0}) {
    step = f * decade;
    if (step >= raw) break;
  }
  // By index, not by adding steps: no drift, and a bounded count whatever the range.
  const double first = std::ceil(lo / step - 1e-9);
  const double last = std::floor(hi / step + 1e-9);
  std::vector<double> ticks;
  for (double k = first; k <= last && ticks.size() < 100; k += 1.0) ticks.push_back(k * step);
  if (ticks.empty()) ticks.push_back(lo);
  return ticks;
}

void draw_plot(cairo_t* cr, const PlotSpec& spec) {
  for (const auto& s : spec.series) {
    if (s.x.size() != s.y.size() || (!s.error.empty() && s.error.size() != s.y.size())) {
      throw std::invalid_argument("plot '" + spec.title + "': series '" + s.label +
                                  "' has x, y and error of different sizes");
    }
  }
  if (std::all_of(spec.series.begin(), spec.series.end(), [](const Series& s) { return s.x.empty(); })) {
    throw std::invalid_argument("plot '" + spec.title + "': nothing to plot");
  }
  set_colour(cr, paper_colour());
  cairo_rectangle(cr, 0.0, 0.0, spec.width, spec.height);
  cairo_fill(cr);
  const auto [x0, x1] = spec.x_range ? *spec.x_range : data_range(spec, false);
  const auto [y0, y1] = spec.y_range ? *spec.y_range : data_range(spec, true);
  const Axes axes{x0, x1, y0, y1, 80.0, spec.width - 30.0, 50.0, spec.height - 60.0};
  const Rgb ink{0.0, 0.0, 0.0};
  // Grid, ticks and their labels.
  cairo_set_line_width(cr, 1.0);
  const auto xticks = nice_ticks(x0, x1, 8);
  const auto yticks = nice_ticks(y0, y1, 6);
  const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : 1.0;
  const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : 1.0;
  for (double t : xticks) {
    const Vec2 p = axes.at(t, y0);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    line(cr, Vec2(p.x(), axes.top), Vec2(p.x(), axes.bottom));
    cairo_stroke(cr);
    const std::string text = tick_text(t, xstep);
    text_at(cr, Vec2(p.x() - text_width(cr, text, 12.0) / 2.0, axes.bottom + 18.0), text, 12.0, ink);
  }
  for (double t : yticks) {
    const Vec2 p = axes.at(x0, t);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    line(cr, Vec2(axes.left, p.y()), Vec2(axes.right, p.y()));
    cairo_stroke(cr);
    const std::string text = tick_text(t, ystep);
    text_at(cr, Vec2(axes.left - 8.0 - text_width(cr, text, 12.0), p.y() + 4.0), text, 12.0, ink);
  }
  set_colour(cr, ink);
  cairo_rectangle(cr, axes.left, axes.top, axes.right - axes.left, axes.bottom - axes.top);
  cairo_stroke(cr);
  // Series, clipped to the axes.
  double bar_px = 10.0;
  for (const auto& s : spec.series) {
    if (s.style == Series::Style::kBars && s.x.size() > 1) {
      bar_px = std::max(1.0, 0.9 * (axes.at(s.x[1], 0).x() - axes.at(s.x[0], 0).x()));
    }
  }
  cairo_save(cr);
  cairo_rectangle(cr, axes.left, axes.top, axes.right - axes.left, axes.bottom - axes.top);
  cairo_clip(cr);
  for (const auto& s : spec.series) draw_series(cr, axes, s, bar_px);
  cairo_restore(cr);
  // Labels, title, legend.
  text_at(cr, Vec2((axes.left + axes.right) / 2.0 - text_width(cr, spec.x_label, 13.0) / 2.0, spec.height - 18.0),
          spec.x_label, 13.0, ink);
  cairo_save(cr);
  cairo_translate(cr, 20.0, (axes.top + axes.bottom) / 2.0 + text_width(cr, spec.y_label, 13.0) / 2.0);
  cairo_rotate(cr, -std::numbers::pi / 2.0);
  text_at(cr, Vec2(0.0, 0.0), spec.y_label, 13.0, ink);
  cairo_restore(cr);
  text_at(cr, Vec2(axes.left, 30.0), spec.title, 15.0, ink);
  double ly = axes.top + 18.0;
  double legend_w = 0.0;
  for (const auto& s : spec.series) legend_w = std::max(legend_w, text_width(cr, s.label, 12.0));
  const double lx = axes.right - legend_w - 50.0;
  for (const auto& s : spec.series) {
    if (s.label.empty()) continue;
    cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.85);
    cairo_rectangle(cr, lx - 6.0, ly - 12.0, legend_w + 52.0, 18.0);
    cairo_fill(cr);
    set_colour(cr, s.colour);
    cairo_set_line_width(cr, 2.0);
    const double dashes[] = {6.0, 4.0};
    cairo_set_dash(cr, dashes, s.dashed ? 2 : 0, 0.0);
    if (s.style == Series::Style::kBars) {
      cairo_rectangle(cr, lx, ly - 8.0, 28.0, 10.0);
      cairo_fill(cr);
    } else {
      line(cr, Vec2(lx, ly - 4.0), Vec2(lx + 28.0, ly - 4.0));
      cairo_stroke(cr);
    }
    cairo_set_dash(cr, nullptr, 0, 0.0);
    text_at(cr, Vec2(lx + 36.0, ly), s.label, 12.0, ink);
    ly += 18.0;
  }
}

void write_plot(const std::string& path, const PlotSpec& spec) { write_plots(path, {spec}); }

void write_plots(const std::string& path, const std::vector<PlotSpec>& panels) {
  if (panels.empty()) throw std::invalid_argument("plot " + path + ": no panel");
  int width = 0;
  int height = 0;
  for (const auto& p : panels) {
    width += p.width;
    height = std::max(height, p.height);
  }
  Canvas canvas(path, width, height);
  double x = 0.0;
  for (const auto& p : panels) {
    cairo_save(canvas.cr);
    cairo_translate(canvas.cr, x, 0.0);
    draw_plot(canvas.cr, p);
    cairo_restore(canvas.cr);
    x += p.width;
  }
  canvas.finish();
}

}  // namespace swarm::render
