#include "agent/replica_trace.hpp"

#include <stdexcept>

namespace swarm {

ReplicaTrace::ReplicaTrace(const std::string& path, RobotId robot) : out_(path), path_(path), robot_(robot) {
  if (!out_) throw std::runtime_error("--replica-trace: cannot write " + path);
}

void ReplicaTrace::record(double t_s, Step step, const CoverageReplica& replica) {
  if (replica.covered_cells() != covered_) write(t_s, step, replica, false);
}

void ReplicaTrace::finish(double t_s, Step step, const CoverageReplica& replica) { write(t_s, step, replica, true); }

void ReplicaTrace::write(double t_s, Step step, const CoverageReplica& replica, bool end) {
  covered_ = replica.covered_cells();
  static constexpr char kHex[] = "0123456789abcdef";
  std::string cells((static_cast<std::size_t>(replica.cell_count()) + 3) / 4, '0');
  for (int c = 0; c < replica.cell_count(); ++c) {
    if (!replica.covered(static_cast<CellIndex>(c))) continue;
    auto& digit = cells[static_cast<std::size_t>(c / 4)];
    const int value = (digit <= '9' ? digit - '0' : digit - 'a' + 10) | (1 << (c % 4));
    digit = kHex[value];
  }
  out_ << "{\"robot\": " << robot_ << ", \"t\": " << std::fixed << t_s << ", \"step\": " << step
       << ", \"covered\": " << covered_ << ", \"cells\": \"" << cells << "\"" << (end ? ", \"end\": true" : "")
       << "}\n";
  out_.flush();
  if (!out_) throw std::runtime_error("--replica-trace: writing " + path_ + " failed");
}

}  // namespace swarm
