#include "idl/proto/snapshot_codec.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "snapshot.pb.h"

namespace swarm {
namespace {

constexpr std::uint32_t kFormatVersion = 1;

void put(const Vec2& v, snapshot::Point* out) {
  out->set_x(v.x());
  out->set_y(v.y());
}

void put(const TargetReport& t, snapshot::Target* out) {
  out->set_target(t.target);
  out->set_reporter(t.reporter);
  out->set_step(t.step);
  put(t.position, out->mutable_position());
}

/// Thrown inside decoding, caught at its top: what is wrong, where.
struct Bad : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Vec2 get(const snapshot::Point& p, const std::string& where) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) throw Bad(where + " is not finite");
  return Vec2(p.x(), p.y());
}

RobotId robot_id(std::uint64_t id, int robots, const std::string& where) {
  if (id >= static_cast<std::uint64_t>(robots)) {
    throw Bad(where + " " + std::to_string(id) + " out of range (robots: " + std::to_string(robots) + ")");
  }
  return static_cast<RobotId>(id);
}

TargetReport get(const snapshot::Target& t, int robots, const std::string& where) {
  return TargetReport{t.target(), robot_id(t.reporter(), robots, where + ".reporter"), t.step(),
                      get(t.position(), where + ".position")};
}

RobotReplica get(const snapshot::Robot& r, const std::string& where) {
  RobotReplica out;
  if (r.cells_size() != r.counts_size()) throw Bad(where + ": cells and counts differ in length");
  for (int i = 0; i < r.cells_size(); ++i) {
    if (r.counts(i) == 0 || r.counts(i) > std::numeric_limits<std::uint16_t>::max()) {
      throw Bad(where + ".counts[" + std::to_string(i) + "] " + std::to_string(r.counts(i)) + " out of range 1..65535");
    }
    if (i > 0 && r.cells(i) <= r.cells(i - 1)) throw Bad(where + ".cells not strictly increasing");
    out.counts.emplace_back(r.cells(i), static_cast<std::uint16_t>(r.counts(i)));
  }
  if (r.has_position()) out.position = get(r.position(), where + ".position");
  out.position_step = r.position_step();
  out.hits.assign(r.hits().begin(), r.hits().end());
  out.hits_step = r.hits_step();
  out.retired = r.retired();
  if (r.has_dead_since()) out.dead_since = r.dead_since();
  for (const auto& span : r.past_deaths()) out.past_deaths.emplace_back(span.from(), span.back());
  out.remaining = r.remaining();
  out.uncovered_sum = get(r.uncovered_sum(), where + ".uncovered_sum");
  out.works_in = r.works_in();
  out.target_of = r.target_of();
  return out;
}

}  // namespace

std::vector<std::uint8_t> encode_snapshot(const ReplicaSnapshot& s) {
  snapshot::Replica out;
  out.set_format_version(kFormatVersion);
  out.set_sender(s.sender);
  out.set_joiner(s.joiner);
  out.set_step(s.step);
  for (const RobotReplica& r : s.robots) {
    snapshot::Robot* robot = out.add_robots();
    for (const auto& [cell, count] : r.counts) {
      robot->add_cells(cell);
      robot->add_counts(count);
    }
    if (r.position) put(*r.position, robot->mutable_position());
    robot->set_position_step(r.position_step);
    for (std::int64_t key : r.hits) robot->add_hits(key);
    robot->set_hits_step(r.hits_step);
    robot->set_retired(r.retired);
    if (r.dead_since) robot->set_dead_since(*r.dead_since);
    for (const auto& [from, back] : r.past_deaths) {
      snapshot::Span* span = robot->add_past_deaths();
      span->set_from(from);
      span->set_back(back);
    }
    robot->set_remaining(r.remaining);
    put(r.uncovered_sum, robot->mutable_uncovered_sum());
    robot->set_works_in(r.works_in);
    robot->set_target_of(r.target_of);
  }
  for (RobotId o : s.owner) out.add_owner(o);
  for (const Vec2& site : s.sites) put(site, out.add_sites());
  for (CellIndex c : s.blocked) out.add_blocked(c);
  for (const auto& t : s.known_targets) put(t, out.add_known_targets());
  for (const auto& t : s.sightings) put(t, out.add_sightings());
  out.set_trapping(s.trapping);
  const std::string bytes = out.SerializeAsString();
  return std::vector<std::uint8_t>(bytes.begin(), bytes.end());
}

DecodedSnapshot decode_snapshot(const std::vector<std::uint8_t>& bytes, int robots) {
  snapshot::Replica in;
  if (!in.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return {std::nullopt, "snapshot: " + std::to_string(bytes.size()) + " bytes that are no snapshot.proto Replica"};
  }
  try {
    if (in.format_version() != kFormatVersion) {
      throw Bad("format_version " + std::to_string(in.format_version()) + " (this build reads " +
                std::to_string(kFormatVersion) + ")");
    }
    if (in.robots_size() != robots) {
      throw Bad(std::to_string(in.robots_size()) + " robots, the mission has " + std::to_string(robots));
    }
    ReplicaSnapshot s;
    s.sender = robot_id(in.sender(), robots, "sender");
    s.joiner = robot_id(in.joiner(), robots, "joiner");
    s.step = in.step();
    for (int i = 0; i < in.robots_size(); ++i) s.robots.push_back(get(in.robots(i), "robots[" + std::to_string(i) + "]"));
    for (std::uint32_t o : in.owner()) s.owner.push_back(robot_id(o, robots, "owner"));
    for (int i = 0; i < in.sites_size(); ++i) s.sites.push_back(get(in.sites(i), "sites[" + std::to_string(i) + "]"));
    s.blocked.assign(in.blocked().begin(), in.blocked().end());
    for (int i = 0; i < in.known_targets_size(); ++i) {
      s.known_targets.push_back(get(in.known_targets(i), robots, "known_targets[" + std::to_string(i) + "]"));
    }
    for (int i = 0; i < in.sightings_size(); ++i) {
      s.sightings.push_back(get(in.sightings(i), robots, "sightings[" + std::to_string(i) + "]"));
    }
    s.trapping = in.trapping();
    return {std::move(s), ""};
  } catch (const Bad& e) {
    return {std::nullopt, std::string("snapshot: ") + e.what()};
  }
}

}  // namespace swarm
