// Pictures of a recording (tools/render/core): sizes, and the colours of the pixels at
// the places robots, cells and borders are computed to be.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cairo.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "deploy/inproc_driver.hpp"
#include "idl/proto/scenario_loader.hpp"
#include "tools/render/core/picture.hpp"
#include "tools/render/core/plot.hpp"
#include "tests/unit/test_files.hpp"
#include "tools/render/core/run_plots.hpp"

namespace swarm::render {
namespace {

using test::temp_path;

/// A decoded PNG.
class Png {
 public:
  explicit Png(const std::string& path) : surface_(cairo_image_surface_create_from_png(path.c_str())) {}
  ~Png() { cairo_surface_destroy(surface_); }
  Png(const Png&) = delete;
  Png& operator=(const Png&) = delete;
  bool ok() const { return cairo_surface_status(surface_) == CAIRO_STATUS_SUCCESS; }
  int width() const { return cairo_image_surface_get_width(surface_); }
  int height() const { return cairo_image_surface_get_height(surface_); }
  /// Colour of the pixel holding point `p` (px), channels 0..255.
  std::array<int, 3> at(const Vec2& p) const {
    const int x = static_cast<int>(std::floor(p.x()));
    const int y = static_cast<int>(std::floor(p.y()));
    const unsigned char* row = cairo_image_surface_get_data(surface_) + y * cairo_image_surface_get_stride(surface_);
    const std::uint32_t v = reinterpret_cast<const std::uint32_t*>(row)[x];
    return {static_cast<int>(v >> 16 & 0xff), static_cast<int>(v >> 8 & 0xff), static_cast<int>(v & 0xff)};
  }

 private:
  cairo_surface_t* surface_;
};

std::array<int, 3> bytes(const Rgb& c) {
  return {static_cast<int>(std::lround(c.r * 255)), static_cast<int>(std::lround(c.g * 255)),
          static_cast<int>(std::lround(c.b * 255))};
}

/// 10 x 8 m, 1 m cells; robot 0 searching at (2.5, 2.5), robot 1 trapping at (7.2, 5.1),
/// robot 2 dead at (5.5, 1.5); cell (0, 0) visited 4 times, cell (1, 0) once; cells with
/// x >= 5 m owned by robot 1.
Recording known_recording() {
  Recording rec;
  RecordingHeader& h = rec.header;
  h.scenario = "known";
  h.controller = "bc";
  h.field_width = 10.0;
  h.field_height = 8.0;
  h.cell_length = 1.0;
  h.cols = 10;
  h.rows = 8;
  h.sensing_range = 1.0 / std::sqrt(2.0);
  h.body_radius = 0.05;
  h.robots = 3;
  h.free_cells = 80;
  RecordedStep s;
  s.step = 42;
  s.robots = {RecordedRobot{Pose2{Vec2(2.5, 2.5), 0.0}, AgentMode::kSearching, true},
              RecordedRobot{Pose2{Vec2(7.2, 5.1), 1.0}, AgentMode::kTrapping, true},
              RecordedRobot{Pose2{Vec2(5.5, 1.5), 0.0}, AgentMode::kFailed, false}};
  s.visits = {0, 0, 0, 0, 1};
  for (int row = 0; row < 8; ++row) s.owner_runs.insert(s.owner_runs.end(), {0, 5, 1, 5});
  s.covered_cells = 2;
  rec.steps.push_back(s);
  return rec;
}

TEST(Render, APictureHasItsSizeAndTheRobotsAndCellsWhereTheyAre) {
  const Recording rec = known_recording();
  ReplayState state(rec.header);
  state.apply(rec.steps[0]);
  Trails trails;
  trails.add(rec.steps[0]);
  const FieldView view = view_for(rec.header, 500);  // 50 px per m
  EXPECT_DOUBLE_EQ(view.px_per_m, 50.0);
  // Analytically: the field's top-left corner at the margin, y down.
  EXPECT_EQ(view.to_pixel(Vec2(0.0, 8.0)), Vec2(24.0, 24.0));
  EXPECT_EQ(view.to_pixel(Vec2(2.5, 2.5)), Vec2(24.0 + 125.0, 24.0 + 275.0));
  const std::string path = temp_path("known.png");
  write_picture(path, view, rec.header, state, trails);
  const Png png(path);
  ASSERT_TRUE(png.ok());
  EXPECT_EQ(png.width(), 2 * 24 + 500 + 230);
  EXPECT_EQ(png.height(), 2 * 24 + 400);
  EXPECT_EQ(png.at(Vec2(149.5, 299.5)), bytes(mode_colour(AgentMode::kSearching)));
  EXPECT_EQ(png.at(view.to_pixel(Vec2(7.2, 5.1))), bytes(mode_colour(AgentMode::kTrapping)));
  EXPECT_EQ(png.at(view.to_pixel(Vec2(5.5, 1.5))), bytes(mode_colour(AgentMode::kFailed)));
  // Cell (0, 0), 4 visits: white; cell (1, 0), 1 visit: grey; cell (8, 1): never, black.
  EXPECT_EQ(png.at(view.to_pixel(Vec2(0.5, 0.3))), bytes(visits_colour(4)));
  EXPECT_EQ(bytes(visits_colour(4)), (std::array<int, 3>{255, 255, 255}));
  EXPECT_EQ(png.at(view.to_pixel(Vec2(1.5, 0.3))), bytes(visits_colour(1)));
  EXPECT_EQ(png.at(view.to_pixel(Vec2(8.5, 1.5))), (std::array<int, 3>{0, 0, 0}));
  // The Voronoi border at x = 5 m: blue, not black, between the owners.
  const auto border = png.at(view.to_pixel(Vec2(5.0, 6.5)) - Vec2(0.5, 0.0));
  EXPECT_GT(border[2], 150);
  EXPECT_LT(border[0], 60);
  // Outside the field: paper.
  EXPECT_EQ(png.at(Vec2(5.0, 5.0)), (std::array<int, 3>{255, 255, 255}));
  std::filesystem::remove(path);
}

TEST(Render, TheRobotsOfARecordedRunAreDrawnAtTheirRecordedPositions) {
  const MissionConfig mission = default_scenario({"field { width: 16 height: 12 } robots { count: 5 } seed: 9",
                                                  "failure { robot: 3 step: 30 }"});
  const std::string path = temp_path("run.pb");
  (void)test::record_run(mission, path);
  const Recording rec = read_recording(path);
  ReplayState state(rec.header);
  Trails trails;
  const std::size_t middle = std::min<std::size_t>(rec.steps.size() - 1, 35);  // after the failure
  for (std::size_t i = 0; i <= middle; ++i) {
    state.apply(rec.steps[i]);
    trails.add(rec.steps[i]);
  }
  const FieldView view = view_for(rec.header, 640);
  const std::string png_path = temp_path("run.png");
  write_picture(png_path, view, rec.header, state, trails);
  const Png png(png_path);
  ASSERT_TRUE(png.ok());
  const auto& robots = rec.steps[middle].robots;
  int checked = 0;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    bool alone = true;  // another robot's disc would cover this one's centre
    for (std::size_t j = i + 1; j < robots.size(); ++j) {
      alone = alone && (robots[i].pose.position - robots[j].pose.position).norm() * view.px_per_m > 10.0;
    }
    if (!alone) continue;
    const AgentMode mode = robots[i].alive ? robots[i].mode : AgentMode::kFailed;
    EXPECT_EQ(png.at(view.to_pixel(robots[i].pose.position)), bytes(mode_colour(mode))) << "robot " << i;
    ++checked;
  }
  EXPECT_GE(checked, 3);
  EXPECT_FALSE(robots[3].alive);  // killed at step 30, drawn red (checked above when alone)
  // SVG of the same.
  const std::string svg_path = temp_path("run.svg");
  write_picture(svg_path, view, rec.header, state, trails);
  std::ifstream svg(svg_path);
  std::stringstream text;
  text << svg.rdbuf();
  EXPECT_NE(text.str().find("<svg"), std::string::npos);
  // Plots of the run.
  const std::string dir = temp_path("plots");
  std::filesystem::create_directories(dir);
  write_run_plots(rec, dir, "png");
  EXPECT_TRUE(Png((std::filesystem::path(dir) / "coverage.png").string()).ok());
  EXPECT_TRUE(Png((std::filesystem::path(dir) / "visits.png").string()).ok());
  for (const auto& p : {path, png_path, svg_path}) std::filesystem::remove(p);
  std::filesystem::remove_all(dir);
}

TEST(Plot, TicksAreRoundAndCoverTheRange) {
  EXPECT_EQ(nice_ticks(0.0, 100.0, 5), (std::vector<double>{0, 20, 40, 60, 80, 100}));
  EXPECT_EQ(nice_ticks(3.0, 31.0, 3), (std::vector<double>{10, 20, 30}));
  const auto small = nice_ticks(0.0, 0.35, 4);
  EXPECT_NEAR(small[1] - small[0], 0.1, 1e-12);
}

TEST(Plot, BadSeriesAndBadBenchFilesAreRefusedByName) {
  PlotSpec spec;
  spec.series.push_back(Series{"broken", {1, 2}, {1}, {}, {}, Series::Style::kLine, false});
  EXPECT_THROW(write_plot(temp_path("x.png"), spec), std::invalid_argument);
  spec.series[0].y = {1, 2};
  EXPECT_THROW(write_plot(temp_path("x.jpg"), spec), std::invalid_argument);
  const std::string json = temp_path("bench.json");
  // The message write_bench_plot refuses `text` with.
  auto refusal = [&](const std::string& text) {
    std::ofstream(json, std::ios::trunc) << text;
    try {
      write_bench_plot(json, temp_path("bench.png"));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(refusal(R"({"experiment": "E9", "table": []})").find("no 'plots'"), std::string::npos);
  EXPECT_NE(refusal(R"({"plots": [{"title": "t", "x_label": "x", "y_label": "y",
      "series": [{"label": "a", "x": [1, 2], "y": [3, 4], "style": "zigzag"}]}]})")
                .find("plots[0].series[0]: unknown style 'zigzag'"),
            std::string::npos);
  std::ofstream(json, std::ios::trunc) << R"({"plots": [{"title": "t", "x_label": "x", "y_label": "y",
      "series": [{"label": "a", "x": [1, 2], "y": [3, 4], "error": [0.5, 0.5]}]}]})";
  const std::string png = temp_path("bench.png");
  write_bench_plot(json, png);
  EXPECT_TRUE(Png(png).ok());
  EXPECT_EQ(Png(png).width(), 560);
  std::filesystem::remove(json);
  std::filesystem::remove(png);
}

}  // namespace
}  // namespace swarm::render
