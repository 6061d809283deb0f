#pragma once
// Helpers of the unit tests that write files: temporary names, whole-file I/O, and an
// in-process run recorded to a file.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "deploy/inproc_driver.hpp"
#include "world/run_recorder.hpp"

namespace swarm::test {

/// A file name in the temporary folder, unique to this process and `name`.
inline std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("swarm_test_" + std::to_string(::getpid()) + "_" + name)).string();
}

inline std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

/// Runs `mission` in-process, recording every `every` steps to `path`; returns the summary.
inline RunSummary record_run(const MissionConfig& mission, const std::string& path, Step every = 1) {
  std::unique_ptr<RunRecorder> recorder;
  {
    const WorldSim start(mission);
    recorder = std::make_unique<RunRecorder>(path, start, every, "--test");
  }
  const RunSummary s = run_inproc(mission, {}, [&](const WorldSim& w, const auto& c) { recorder->record(w, c); });
  recorder->finish(s);
  return s;
}

}  // namespace swarm::test
