#include "tools/render/core/run_plots.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/summary.hpp"
#include "tools/render/core/plot.hpp"

namespace swarm::render {
namespace {

/// Colours of a panel's series, in order (ours first, the paper's second).
constexpr Rgb kSeriesColours[] = {{0.12, 0.47, 0.71}, {0.84, 0.15, 0.16}, {0.17, 0.63, 0.17}, {1.00, 0.50, 0.05},
                                  {0.58, 0.40, 0.74}};

}  // namespace

void write_run_plots(const Recording& rec, const std::string& dir, const std::string& ext) {
  const std::string name = rec.header.scenario + " (" + rec.header.controller + ", " + std::to_string(rec.header.robots) +
                           " robots, seed " + std::to_string(rec.header.seed) + ")";
  PlotSpec coverage;
  coverage.title = "Coverage against step: " + name;
  coverage.x_label = "step";
  coverage.y_label = "free cells covered (%)";
  Series s;
  s.label = "coverage (ground truth)";
  for (const auto& step : rec.steps) {
    s.x.push_back(step.step);
    s.y.push_back(rec.header.free_cells > 0 ? 100.0 * step.covered_cells / rec.header.free_cells : 0.0);
  }
  coverage.series.push_back(s);
  coverage.y_range = std::make_pair(0.0, 100.0);
  write_plot((std::filesystem::path(dir) / ("coverage." + ext)).string(), coverage);

  ReplayState state(rec.header);
  for (const auto& step : rec.steps) state.apply(step);
  std::vector<double> bins;
  for (CellIndex c = 0; c < state.visits().size(); ++c) {
    if (!state.free(c)) continue;
    const auto v = state.visits()[c];
    if (bins.size() <= v) bins.resize(v + 1, 0.0);
    bins[v] += 1.0;
  }
  PlotSpec hist;
  hist.title = "Visits per free cell at step " + std::to_string(rec.steps.back().step) + ": " + name;
  hist.x_label = "visits";
  hist.y_label = "cells";
  Series bars;
  bars.label = "cells with that many visits";
  bars.style = Series::Style::kBars;
  for (std::size_t v = 0; v < bins.size(); ++v) {
    bars.x.push_back(static_cast<double>(v));
    bars.y.push_back(bins[v]);
  }
  hist.series.push_back(bars);
  hist.x_range = std::make_pair(-0.5, std::max(4.5, static_cast<double>(bins.size()) - 0.5));
  write_plot((std::filesystem::path(dir) / ("visits." + ext)).string(), hist);
}

bool report_against_summary(const Recording& rec, const ReplayState& state, std::ostream& out) {
  char line[256];
  std::snprintf(line, sizeof line, "replayed %zu frames to step %u: coverage %.2f %%, re-covered %.3f %%, redundancy %.4f",
                rec.steps.size(), rec.steps.empty() ? 0u : rec.steps.back().step, state.coverage_pct(),
                state.recovered_rate_pct(), state.redundancy());
  out << line << "\n";
  if (!rec.summary_json) {
    out << "no summary recorded (the run did not end): nothing to compare\n";
    return true;
  }
  RunSummary s;
  try {
    s = summary_from_json(*rec.summary_json);
  } catch (const std::exception& e) {
    out << "the recorded summary cannot be read: " << e.what() << "\n";
    return false;
  }
  // With --record-every K, full coverage came between two recorded steps.
  const auto full = state.full_coverage_step();
  const bool full_agrees =
      !s.steps_to_full_coverage
          ? !full
          : full && *s.steps_to_full_coverage <= static_cast<std::int64_t>(*full) &&
                (!state.step_before_full_coverage() ||
                 *s.steps_to_full_coverage > static_cast<std::int64_t>(*state.step_before_full_coverage()));
  const bool same = s.covered_cells == state.covered_cells() &&
                    std::abs(s.recovered_rate_pct - state.recovered_rate_pct()) < 1e-9 &&
                    std::abs(s.redundancy - state.redundancy()) < 1e-9 && full_agrees;
  std::snprintf(line, sizeof line, "recorded summary: coverage %.2f %%, re-covered %.3f %%, redundancy %.4f: %s",
                s.coverage_pct, s.recovered_rate_pct, s.redundancy, same ? "the same" : "DIFFERENT");
  out << line << "\n";
  return same;
}

void write_bench_plot(const std::string& json_path, const std::string& out_path) {
  std::ifstream in(json_path);
  if (!in) throw std::invalid_argument("bench plot: cannot read " + json_path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("bench plot: " + json_path + " is not JSON: " + e.what());
  }
  if (!j.contains("plots") || !j["plots"].is_array() || j["plots"].empty()) {
    throw std::invalid_argument("bench plot: " + json_path + " has no 'plots' (scripts/bench writes them)");
  }
  std::vector<PlotSpec> panels;
  for (std::size_t p = 0; p < j["plots"].size(); ++p) {
    const auto& jp = j["plots"][p];
    const std::string where = json_path + ": plots[" + std::to_string(p) + "]";
    try {
      PlotSpec spec;
      spec.title = jp.at("title").get<std::string>();
      spec.x_label = jp.at("x_label").get<std::string>();
      spec.y_label = jp.at("y_label").get<std::string>();
      spec.y_from_zero = jp.value("y_from_zero", true);
      spec.width = 560;
      spec.height = 420;
      for (std::size_t i = 0; i < jp.at("series").size(); ++i) {
        const auto& js = jp["series"][i];
        Series s;
        s.label = js.at("label").get<std::string>();
        s.x = js.at("x").get<std::vector<double>>();
        s.y = js.at("y").get<std::vector<double>>();
        if (js.contains("error")) s.error = js["error"].get<std::vector<double>>();
        s.dashed = js.value("dashed", false);
        const std::string style = js.value("style", "line_points");
        if (style == "line") {
          s.style = Series::Style::kLine;
        } else if (style == "points") {
          s.style = Series::Style::kPoints;
        } else if (style == "bars") {
          s.style = Series::Style::kBars;
        } else if (style == "line_points") {
          s.style = Series::Style::kLinePoints;
        } else {
          throw std::invalid_argument(where + ".series[" + std::to_string(i) + "]: unknown style '" + style + "'");
        }
        s.colour = kSeriesColours[i % std::size(kSeriesColours)];
        spec.series.push_back(std::move(s));
      }
      panels.push_back(std::move(spec));
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument("bench plot: " + where + ": " + e.what());
    }
  }
  write_plots(out_path, panels);
}

}  // namespace swarm::render
