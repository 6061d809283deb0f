#pragma once
/// Plots of a recorded run and of the experiment suite's tables.
#include <ostream>
#include <string>

#include "idl/proto/recording.hpp"

namespace swarm::render {

/// coverage.EXT (coverage % against step) and visits.EXT (histogram of visits per free
/// cell at the end) in `dir`; `ext` is png or svg.
/// @throws std::runtime_error if a file cannot be written.
void write_run_plots(const Recording& rec, const std::string& dir, const std::string& ext);

/// Prints the metrics rebuilt from the frames (`state`: every step applied) beside the
/// recorded summary's. @returns false if they differ (or the summary is unreadable).
bool report_against_summary(const Recording& rec, const ReplayState& state, std::ostream& out);

/// The plot beside a table of scripts/bench: the panels of its JSON's "plots" (title,
/// x_label, y_label, y_from_zero, series of label, x, y, error, style, dashed) side by
/// side; for E1, steps and re-covered rate against robots with the paper's (Fig. 6).
/// @throws std::invalid_argument naming the file and the field if the JSON has no such
/// plots or a bad one; std::runtime_error if writing fails.
void write_bench_plot(const std::string& json_path, const std::string& out_path);

}  // namespace swarm::render
