// The agent's replica trace (agent/replica_trace.hpp): what scripts/bench wall reads.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "agent/replica_trace.hpp"

namespace swarm {
namespace {

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(ReplicaTrace, WritesTheCoveredCellsAsHexBitsWheneverTheyGrow) {
  const std::string path = (std::filesystem::temp_directory_path() / "swarm_replica_trace_test.jsonl").string();
  {
    ReplicaTrace trace(path, 3);
    CoverageReplica replica(2, 9);
    trace.record(1.5, 0, replica);  // nothing covered: the first line all the same
    replica.add_visit(0, 0);
    replica.add_visit(1, 5);
    replica.add_visit(1, 8);
    trace.record(2.0, 4, replica);
    replica.add_visit(0, 5);  // a second visit: no new cell, no line
    trace.record(2.5, 5, replica);
    trace.finish(3.0, 6, replica);
  }
  const auto lines = lines_of(path);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[2].find("\"covered\": 3, \"cells\": \"121\", \"end\": true}"), std::string::npos) << lines[2];
  EXPECT_NE(lines[0].find("\"robot\": 3"), std::string::npos);
  EXPECT_NE(lines[0].find("\"cells\": \"000\""), std::string::npos);
  // Cells 0, 5 and 8: bit 0 of digit 0, bit 1 of digit 1, bit 0 of digit 2.
  EXPECT_NE(lines[1].find("\"step\": 4, \"covered\": 3, \"cells\": \"121\""), std::string::npos) << lines[1];
  std::filesystem::remove(path);
  EXPECT_THROW(ReplicaTrace("/nonexistent-folder/trace.jsonl", 0), std::runtime_error);
}

}  // namespace
}  // namespace swarm
