#include "tools/render/core/picture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "tools/render/core/drawing.hpp"

namespace swarm::render {
namespace {

/// Trail colours, by robot id (cycled).
constexpr Rgb kPalette[] = {{0.12, 0.47, 0.71}, {1.00, 0.50, 0.05}, {0.17, 0.63, 0.17}, {0.84, 0.15, 0.16},
                            {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29}, {0.89, 0.47, 0.76}, {0.50, 0.50, 0.50},
                            {0.74, 0.74, 0.13}, {0.09, 0.75, 0.81}};
constexpr Rgb kVoronoi{0.0, 0.75, 1.0};
constexpr Rgb kTarget{1.0, 0.0, 1.0};
constexpr Rgb kRing{1.0, 0.85, 0.0};

/// Smallest radius (px) a robot is drawn with, whatever the scale.
constexpr double kMinRobotPx = 4.0;

/// One pixel per cell, scaled up without smoothing (small in SVG too); the field's clip
/// cuts the partial cells at the far edges.
void draw_concentration(cairo_t* cr, const FieldView& view, const RecordingHeader& h, const ReplayState& state) {
  cairo_surface_t* cells = cairo_image_surface_create(CAIRO_FORMAT_RGB24, h.cols, h.rows);
  check_cairo(cairo_surface_status(cells), "concentration map");
  cairo_surface_flush(cells);
  unsigned char* data = cairo_image_surface_get_data(cells);
  const int stride = cairo_image_surface_get_stride(cells);
  auto byte = [](double v) { return static_cast<std::uint32_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  for (int row = 0; row < h.rows; ++row) {
    // Image rows go down, grid rows go up.
    auto* out = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(h.rows - 1 - row) * stride);
    for (int col = 0; col < h.cols; ++col) {
      const auto c = static_cast<CellIndex>(row * h.cols + col);
      const Rgb colour = state.free(c) ? visits_colour(state.visits()[c]) : obstacle_colour();
      out[col] = byte(colour.r) << 16 | byte(colour.g) << 8 | byte(colour.b);
    }
  }
  cairo_surface_mark_dirty(cells);
  cairo_save(cr);
  // The grid's top-left corner: rows * L above the origin.
  const Vec2 corner = view.to_pixel(Vec2(0.0, h.rows * h.cell_length));
  cairo_translate(cr, corner.x(), corner.y());
  const double scale = h.cell_length * view.px_per_m;
  cairo_scale(cr, scale, scale);
  cairo_set_source_surface(cr, cells, 0.0, 0.0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo_paint(cr);
  cairo_restore(cr);
  cairo_surface_destroy(cells);
}

/// The borders between cells of different owners.
void draw_voronoi(cairo_t* cr, const FieldView& view, const RecordingHeader& h, const ReplayState& state) {
  const auto& owners = state.owners();
  set_colour(cr, kVoronoi);
  cairo_set_line_width(cr, 1.5);
  const double L = h.cell_length;
  for (int row = 0; row < h.rows; ++row) {
    for (int col = 0; col < h.cols; ++col) {
      const RobotId mine = owners[static_cast<std::size_t>(row * h.cols + col)];
      if (col + 1 < h.cols && owners[static_cast<std::size_t>(row * h.cols + col + 1)] != mine) {
        line(cr, view.to_pixel(Vec2((col + 1) * L, row * L)), view.to_pixel(Vec2((col + 1) * L, std::min(h.field_height, (row + 1) * L))));
      }
      if (row + 1 < h.rows && owners[static_cast<std::size_t>((row + 1) * h.cols + col)] != mine) {
        line(cr, view.to_pixel(Vec2(col * L, (row + 1) * L)), view.to_pixel(Vec2(std::min(h.field_width, (col + 1) * L), (row + 1) * L)));
      }
    }
  }
  cairo_stroke(cr);
}

void shape_path(cairo_t* cr, const FieldView& view, const Shape& shape) {
  if (shape.kind == Shape::Kind::kCircle) {
    const Vec2 c = view.to_pixel(shape.centre);
    cairo_new_sub_path(cr);
    cairo_arc(cr, c.x(), c.y(), shape.radius * view.px_per_m, 0.0, 2.0 * std::numbers::pi);
    return;
  }
  for (std::size_t i = 0; i < shape.vertices.size(); ++i) {
    const Vec2 p = view.to_pixel(shape.vertices[i]);
    if (i == 0) {
      cairo_move_to(cr, p.x(), p.y());
    } else {
      cairo_line_to(cr, p.x(), p.y());
    }
  }
  cairo_close_path(cr);
}

void draw_obstacles(cairo_t* cr, const FieldView& view, const RecordingHeader& h, const RecordedStep& step) {
  std::size_t moving = 0;
  for (const auto& o : h.obstacles) {
    Shape shape = o.shape;
    if (o.moving && moving < step.obstacles.size()) shape = shape.translated(step.obstacles[moving++] - o.shape.centre);
    shape_path(cr, view, shape);
    set_colour(cr, obstacle_colour());
    cairo_fill_preserve(cr);
    set_colour(cr, Rgb{0.25, 0.12, 0.03});
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
  }
}

void draw_trails(cairo_t* cr, const FieldView& view, const Trails& trails, Step now, Step trail_steps) {
  cairo_set_line_width(cr, 1.2);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  const Step from = trail_steps == 0 || now < trail_steps ? 0 : now - trail_steps;
  for (std::size_t i = 0; i < trails.per_robot.size(); ++i) {
    const auto& trail = trails.per_robot[i];
    auto first = std::lower_bound(trail.begin(), trail.end(), from, [](const auto& p, Step s) { return p.first < s; });
    if (trail.end() - first < 2) continue;
    const Rgb c = kPalette[i % std::size(kPalette)];
    cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.85);
    const Vec2 start = view.to_pixel(first->second);
    cairo_move_to(cr, start.x(), start.y());
    for (auto it = first + 1; it != trail.end(); ++it) {
      const Vec2 p = view.to_pixel(it->second);
      cairo_line_to(cr, p.x(), p.y());
    }
    cairo_stroke(cr);
  }
}

void draw_targets(cairo_t* cr, const FieldView& view, const RecordingHeader& h, const RecordedStep& step) {
  for (std::size_t k = 0; k < step.targets.size(); ++k) {
    const Vec2 p = view.to_pixel(step.targets[k]);
    if (h.ring_radius > 0.0) {
      const double dashes[] = {4.0, 3.0};
      cairo_set_dash(cr, dashes, 2, 0.0);
      set_colour(cr, kRing);
      cairo_set_line_width(cr, 1.5);
      cairo_new_sub_path(cr);
      cairo_arc(cr, p.x(), p.y(), h.ring_radius * view.px_per_m, 0.0, 2.0 * std::numbers::pi);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0.0);
    }
    const double r = std::max(5.0, h.targets[k].body_radius * view.px_per_m);
    set_colour(cr, kTarget);
    cairo_set_line_width(cr, 2.5);
    line(cr, p + Vec2(-r, -r), p + Vec2(r, r));
    line(cr, p + Vec2(-r, r), p + Vec2(r, -r));
    cairo_stroke(cr);
  }
}

double robot_radius_px(const FieldView& view, const RecordingHeader& h) {
  return std::max(kMinRobotPx, h.body_radius * view.px_per_m);
}

void draw_robots(cairo_t* cr, const FieldView& view, const RecordingHeader& h, const RecordedStep& step) {
  const double r = robot_radius_px(view, h);
  for (const auto& robot : step.robots) {
    const Vec2 p = view.to_pixel(robot.pose.position);
    cairo_new_sub_path(cr);
    cairo_arc(cr, p.x(), p.y(), r, 0.0, 2.0 * std::numbers::pi);
    set_colour(cr, mode_colour(robot.alive ? robot.mode : AgentMode::kFailed));
    cairo_fill_preserve(cr);
    set_colour(cr, Rgb{0.0, 0.0, 0.0});
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    if (!robot.alive) continue;
    // Heading: a tick out of the body (the centre keeps the mode's colour).
    const Vec2 dir(std::cos(robot.pose.heading), -std::sin(robot.pose.heading));  // y down
    set_colour(cr, Rgb{1.0, 1.0, 1.0});
    cairo_set_line_width(cr, 1.5);
    line(cr, p + dir * r, p + dir * (r + 4.0));
    cairo_stroke(cr);
  }
}

void draw_step_label(cairo_t* cr, const FieldView& view, const RecordingHeader& h, const ReplayState& state) {
  const RecordedStep& step = *state.current();
  const auto live = std::count_if(step.robots.begin(), step.robots.end(), [](const auto& r) { return r.alive; });
  char text[160];
  std::snprintf(text, sizeof text, "step %u   coverage %.1f %%   live %d / %d", step.step, state.coverage_pct(),
                static_cast<int>(live), h.robots);
  label_box(cr, Vec2(view.margin_px + 6.0, view.margin_px + 6.0), text, 13.0);
}

/// A length of 1, 2 or 5 times a power of ten metres, about `target` pixels long.
double nice_length_m(double px_per_m, double target_px) {
  const double raw = target_px / px_per_m;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0}) {
    if (f * decade * px_per_m >= 0.6 * target_px) return f * decade;
  }
  return 10.0 * decade;
}

void draw_legend(cairo_t* cr, const FieldView& view, const RecordingHeader& h, double x, double y, Step trail_steps) {
  const double r = 6.0;
  auto entry = [&](double yy, const std::string& name, auto&& symbol) {
    symbol(Vec2(x + 10.0, yy));
    text_at(cr, Vec2(x + 26.0, yy + 4.5), name, 12.0, Rgb{0.0, 0.0, 0.0});
  };
  text_at(cr, Vec2(x, y), h.scenario + " (" + h.controller + ", seed " + std::to_string(h.seed) + ")", 12.0,
          Rgb{0.0, 0.0, 0.0});
  y += 22.0;
  const std::pair<AgentMode, const char*> modes[] = {{AgentMode::kSearching, "robot searching"},
                                                     {AgentMode::kLeading, "robot leading"},
                                                     {AgentMode::kTrapping, "robot trapping"},
                                                     {AgentMode::kFinished, "robot finished"},
                                                     {AgentMode::kFailed, "robot failed"}};
  for (const auto& [mode, name] : modes) {
    entry(y, name, [&](const Vec2& p) {
      cairo_new_sub_path(cr);
      cairo_arc(cr, p.x(), p.y(), r, 0.0, 2.0 * std::numbers::pi);
      set_colour(cr, mode_colour(mode));
      cairo_fill_preserve(cr);
      set_colour(cr, Rgb{0.0, 0.0, 0.0});
      cairo_set_line_width(cr, 1.0);
      cairo_stroke(cr);
    });
    y += 18.0;
  }
  auto dash_of = [&](const Rgb& colour) {
    return [&cr, colour](const Vec2& p) {
      set_colour(cr, colour);
      cairo_set_line_width(cr, 1.5);
      line(cr, p - Vec2(8.0, 0.0), p + Vec2(8.0, 0.0));
      cairo_stroke(cr);
    };
  };
  entry(y, trail_steps > 0 ? "trajectory (last " + std::to_string(trail_steps) + " steps)" : "trajectory",
        dash_of(kPalette[0]));
  y += 18.0;
  entry(y, "Voronoi cell border", dash_of(kVoronoi));
  y += 18.0;
  entry(y, "obstacle", [&](const Vec2& p) {
    set_colour(cr, obstacle_colour());
    cairo_rectangle(cr, p.x() - 7.0, p.y() - 6.0, 14.0, 12.0);
    cairo_fill(cr);
  });
  y += 18.0;
  entry(y, h.ring_radius > 0.0 ? "target, trapping ring" : "target", [&](const Vec2& p) {
    set_colour(cr, kTarget);
    cairo_set_line_width(cr, 2.0);
    line(cr, p + Vec2(-5.0, -5.0), p + Vec2(5.0, 5.0));
    line(cr, p + Vec2(-5.0, 5.0), p + Vec2(5.0, -5.0));
    cairo_stroke(cr);
  });
  y += 26.0;
  text_at(cr, Vec2(x, y), "visits per cell", 12.0, Rgb{0.0, 0.0, 0.0});
  y += 8.0;
  for (std::uint32_t v = 0; v <= 4; ++v) {
    const double bx = x + v * 36.0;
    set_colour(cr, visits_colour(v));
    cairo_rectangle(cr, bx, y, 34.0, 14.0);
    cairo_fill_preserve(cr);
    set_colour(cr, Rgb{0.0, 0.0, 0.0});
    cairo_set_line_width(cr, 0.8);
    cairo_stroke(cr);
    text_at(cr, Vec2(bx + 12.0, y + 28.0), v == 4 ? "4+" : std::to_string(v), 11.0, Rgb{0.0, 0.0, 0.0});
  }
  y += 52.0;
  // Scale bar.
  const double metres = nice_length_m(view.px_per_m, 120.0);
  const double px = metres * view.px_per_m;
  set_colour(cr, Rgb{0.0, 0.0, 0.0});
  cairo_set_line_width(cr, 2.0);
  line(cr, Vec2(x, y), Vec2(x + px, y));
  line(cr, Vec2(x, y - 5.0), Vec2(x, y + 5.0));
  line(cr, Vec2(x + px, y - 5.0), Vec2(x + px, y + 5.0));
  cairo_stroke(cr);
  char text[64];
  std::snprintf(text, sizeof text, "%g m", metres);
  text_at(cr, Vec2(x, y + 20.0), text, 12.0, Rgb{0.0, 0.0, 0.0});
  std::snprintf(text, sizeof text, "field %g x %g m, cell %.2f m", h.field_width, h.field_height, h.cell_length);
  text_at(cr, Vec2(x, y + 38.0), text, 11.0, Rgb{0.3, 0.3, 0.3});
}

/// Draws the field part (no legend) with its top-left corner at the view's margin.
void draw_field_only(cairo_t* cr, const FieldView& view, const RecordingHeader& h, const ReplayState& state,
                     const Trails& trails, const Layers& layers) {
  const RecordedStep* step = state.current();
  if (!step) throw std::logic_error("render: no recorded step applied yet");
  const Vec2 top_left = view.to_pixel(Vec2(0.0, h.field_height));
  cairo_save(cr);
  cairo_rectangle(cr, top_left.x(), top_left.y(), h.field_width * view.px_per_m, h.field_height * view.px_per_m);
  cairo_clip(cr);
  if (layers.concentration) {
    draw_concentration(cr, view, h, state);
  } else {
    set_colour(cr, Rgb{0.0, 0.0, 0.0});
    cairo_paint(cr);
  }
  if (layers.voronoi) draw_voronoi(cr, view, h, state);
  draw_obstacles(cr, view, h, *step);
  if (layers.trails) draw_trails(cr, view, trails, step->step, layers.trail_steps);
  draw_targets(cr, view, h, *step);
  draw_robots(cr, view, h, *step);
  cairo_restore(cr);
  set_colour(cr, Rgb{0.0, 0.0, 0.0});
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, top_left.x() - 0.5, top_left.y() - 0.5, h.field_width * view.px_per_m + 1.0,
                  h.field_height * view.px_per_m + 1.0);
  cairo_stroke(cr);
  draw_step_label(cr, view, h, state);
}

}  // namespace

Rgb mode_colour(AgentMode mode) {
  switch (mode) {
    case AgentMode::kSearching: return rgb255(26, 217, 26);
    case AgentMode::kLeading: return rgb255(51, 102, 255);
    case AgentMode::kTrapping: return rgb255(255, 140, 0);
    case AgentMode::kFinished: return rgb255(191, 89, 242);
    case AgentMode::kFailed: break;
  }
  return rgb255(255, 0, 0);
}

Rgb visits_colour(std::uint32_t visits) {
  constexpr int kGrey[] = {0, 80, 140, 200, 255};
  const int g = kGrey[std::min<std::uint32_t>(visits, 4)];
  return rgb255(g, g, g);
}

Rgb obstacle_colour() { return rgb255(140, 69, 18); }
Rgb paper_colour() { return Rgb{1.0, 1.0, 1.0}; }

int FieldView::width() const {
  return 2 * margin_px + static_cast<int>(std::ceil(field_width * px_per_m)) + legend_px;
}

int FieldView::height() const {
  return std::max(2 * margin_px + static_cast<int>(std::ceil(field_height * px_per_m)), legend_px > 0 ? 400 : 0);
}

Vec2 FieldView::to_pixel(const Vec2& p) const {
  return Vec2(margin_px + p.x() * px_per_m, margin_px + (field_height - p.y()) * px_per_m);
}

FieldView view_for(const RecordingHeader& header, int field_px) {
  if (field_px <= 0) throw std::invalid_argument("render: the field size in pixels must be positive");
  FieldView v;
  v.field_width = header.field_width;
  v.field_height = header.field_height;
  v.px_per_m = field_px / std::max(header.field_width, header.field_height);
  return v;
}

void Trails::add(const RecordedStep& step) {
  per_robot.resize(step.robots.size());
  for (std::size_t i = 0; i < step.robots.size(); ++i) {
    if (step.robots[i].alive) per_robot[i].emplace_back(step.step, step.robots[i].pose.position);
  }
}

void draw_field(cairo_t* cr, const FieldView& view, const RecordingHeader& header, const ReplayState& state,
                const Trails& trails, const Layers& layers) {
  draw_field_only(cr, view, header, state, trails, layers);
  if (layers.legend && view.legend_px > 0) {
    draw_legend(cr, view, header, view.width() - view.legend_px + 4.0, view.margin_px + 12.0, layers.trail_steps);
  }
}

Format format_of(const std::string& path) {
  auto ends_with = [&](const char* ext) {
    const std::string e(ext);
    return path.size() >= e.size() && path.compare(path.size() - e.size(), e.size(), e) == 0;
  };
  if (ends_with(".png")) return Format::kPng;
  if (ends_with(".svg")) return Format::kSvg;
  throw std::invalid_argument("render: " + path + ": the picture's name must end in .png or .svg");
}

void write_picture(const std::string& path, const FieldView& view, const RecordingHeader& header,
                   const ReplayState& state, const Trails& trails, const Layers& layers) {
  Canvas canvas(path, view.width(), view.height());
  draw_field(canvas.cr, view, header, state, trails, layers);
  canvas.finish();
}

void write_contact_sheet(const std::string& path, const FieldView& panel_view, const RecordingHeader& header,
                         const std::vector<Moment>& moments) {
  FieldView panel = panel_view;
  panel.legend_px = 0;
  const int pw = panel.width();
  const int ph = 2 * panel.margin_px + static_cast<int>(std::ceil(panel.field_height * panel.px_per_m));
  const int cols = moments.size() > 1 ? 2 : 1;
  const int rows = static_cast<int>((moments.size() + 1) / 2);
  const int legend = panel_view.legend_px > 0 ? panel_view.legend_px : 230;
  Canvas canvas(path, cols * pw + legend, std::max(rows * ph, 400));
  for (std::size_t i = 0; i < moments.size() && i < 4; ++i) {
    cairo_save(canvas.cr);
    cairo_translate(canvas.cr, static_cast<double>(i % 2) * pw, static_cast<double>(i / 2) * ph);
    Layers layers;
    layers.legend = false;
    draw_field(canvas.cr, panel, header, moments[i].state, moments[i].trails, layers);
    cairo_restore(canvas.cr);
  }
  draw_legend(canvas.cr, panel_view, header, cols * pw + 4.0, panel.margin_px + 12.0, Layers{}.trail_steps);
  canvas.finish();
}

void check_cairo(cairo_status_t status, const std::string& what) {
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("render: " + what + ": " + cairo_status_to_string(status));
  }
}

}  // namespace swarm::render
