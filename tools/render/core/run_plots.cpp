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

constexpr Rgb kOurs{0.12, 0.47, 0.71};
constexpr Rgb kPaper{0.84, 0.15, 0.16};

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
  const RunSummary s = summary_from_json(*rec.summary_json);
  const bool same = s.covered_cells == state.covered_cells() &&
                    std::abs(s.recovered_rate_pct - state.recovered_rate_pct()) < 1e-9 &&
                    std::abs(s.redundancy - state.redundancy()) < 1e-9 &&
                    (!s.steps_to_full_coverage ||
                     state.full_coverage_step() == static_cast<Step>(*s.steps_to_full_coverage));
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
  const std::string experiment = j.value("experiment", "");
  if (experiment != "E1" || !j.contains("table") || !j["table"].is_array()) {
    throw std::invalid_argument("bench plot: " + json_path + ": field 'experiment' is '" + experiment +
                                "', only E1 tables (with a 'table' array) are plotted");
  }
  Series steps_ours{"ours (mean, std over " + std::to_string(j.value("seeds", 0)) + " seeds)", {}, {}, {}, kOurs,
                    Series::Style::kLinePoints, false};
  Series steps_paper{"paper, Table I", {}, {}, {}, kPaper, Series::Style::kLinePoints, true};
  Series rec_ours = steps_ours;
  Series rec_paper = steps_paper;
  for (const auto& row : j["table"]) {
    try {
      const double n = row.at("robots").get<double>();
      steps_ours.x.push_back(n);
      steps_ours.y.push_back(row.at("steps_mean").get<double>());
      steps_ours.error.push_back(row.at("steps_std").get<double>());
      rec_ours.x.push_back(n);
      rec_ours.y.push_back(row.at("recovered_pct_mean").get<double>());
      rec_ours.error.push_back(row.at("recovered_pct_std").get<double>());
      if (row.contains("paper") && row["paper"].is_array() && row["paper"].size() == 4) {
        const auto& p = row["paper"];
        steps_paper.x.push_back(n);
        steps_paper.y.push_back(p[0].get<double>());
        steps_paper.error.push_back(p[1].get<double>());
        rec_paper.x.push_back(n);
        rec_paper.y.push_back(p[2].get<double>());
        rec_paper.error.push_back(p[3].get<double>());
      }
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument("bench plot: " + json_path + ": a row of 'table' lacks a number: " + e.what());
    }
  }
  const auto [lo, hi] = std::minmax_element(steps_ours.x.begin(), steps_ours.x.end());
  const auto x_range = steps_ours.x.empty() ? std::make_pair(0.0, 1.0) : std::make_pair(*lo - 2.0, *hi + 2.0);
  PlotSpec steps{"E1: steps to full coverage", "robots", "steps", {steps_ours, steps_paper}, x_range, {}, 560, 420};
  PlotSpec recovered{"E1: re-covered rate", "robots", "cells visited twice or more (%)", {rec_ours, rec_paper},
                     x_range, {}, 560, 420};
  write_plots(out_path, {steps, recovered});
}

}  // namespace swarm::render
