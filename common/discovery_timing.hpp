#pragma once
#include <algorithm>

/// How long a DDS participant of a mission stays known without news (its lease), and how
/// often it announces itself, by the number of participants on the domain.
///
/// Small missions keep the XML profiles' 3 s lease and 1 s announcements
/// (deploy/qos/swarm_profiles.xml), so that a killed process leaves discovery quickly.
/// With many processes on few cores, discovery itself starves the processes for seconds:
/// a 3 s lease then expires, the peer is dropped and discovered again, and discovery
/// never settles (100 agents on 2 cores: not settled in 400 s, and Fast DDS 2.9.1 aborts
/// on an assertion in PDP::check_remote_participant_liveliness when a lease fires for a
/// participant it just dropped). With 30 s and 5 s, the same 100 agents matched in about
/// 20 s (docs/hosts.md, scripts/bench scale). A robot's failure is detected by its
/// robot_state writer's liveliness lease instead (robot_liveliness_for).
namespace swarm {

struct DiscoveryTiming {
  /// Seconds a participant stays known after its last message.
  double lease_s = 3.0;
  /// Seconds between its announcements.
  double announcement_s = 1.0;
};

/// The processes of a mission of `robots` robots on its domain: the world or observer,
/// the agents, and the robots' bridges with `bridges`.
inline int mission_participants(int robots, bool bridges = false) { return 1 + robots * (bridges ? 2 : 1); }

/// Participants up to which the profiles' own timing (DiscoveryTiming{}) is kept.
inline constexpr int kMaxParticipantsForShortLease = 40;

/// Participants past which the lease grows ten times faster: past 120 participants
/// (static endpoint discovery's range in swarm_launch) the start-up of 200 agents on 2
/// cores dropped most announcements for minutes, and a 60 s lease still expired about
/// 19 000 times among them (one run, 2026-12-24, docs/hosts.md); after such drops some
/// endpoint pairs were never matched again.
inline constexpr int kMaxParticipantsForModerateLease = 120;

/// The timing for a mission of `participants` processes on one domain: the profiles' 3 s
/// and 1 s up to kMaxParticipantsForShortLease, then a lease of 0.3 s per participant
/// (30 s at 100) up to kMaxParticipantsForModerateLease, and 3 s per participant past it
/// (603 s at 201), with announcements a third of the lease, at most every 5 s.
inline DiscoveryTiming discovery_timing_for(int participants) {
  if (participants <= kMaxParticipantsForShortLease) return {};
  const double lease = (participants <= kMaxParticipantsForModerateLease ? 0.3 : 3.0) * participants;
  return {lease, std::min(5.0, lease / 3.0)};
}

/// Under DDS-Security, each participant's lease lasts at least this many seconds per
/// participant of the mission. Every pair of participants then runs a handshake (ECDH and
/// ECDSA) and exchanges keys for each pair of endpoints, all at the start. With the
/// profiles' 3 s, 30 secure agents on 2 cores lost peers by lease during it, and a pair
/// that was dropped was not always matched again: in 3 of 9 runs one agent never
/// matched the world (bench security, 2026-12-24; docs/security.md).
inline constexpr double kSecureLeasePerParticipantS = 0.5;

/// The timing of discovery_timing_for(participants), with a secure mission's longer lease.
inline DiscoveryTiming discovery_timing_for(int participants, bool secure) {
  DiscoveryTiming timing = discovery_timing_for(participants);
  if (secure) timing.lease_s = std::max(timing.lease_s, kSecureLeasePerParticipantS * participants);
  return timing;
}

/// Robots up to which a robot's liveliness lease is 1 s (profiles agent_alive_writer and
/// agent_alive_reader); past them, 10 s (the *_large profiles): see robot_liveliness_for.
inline constexpr int kMaxRobotsForShortLiveliness = 119;

struct LivelinessTiming {
  /// Seconds the robot_state writer's liveliness lease lasts (its XML profile's).
  double lease_s = 1.0;
  /// Seconds between the agent's assertions of it.
  double assert_s = 0.5;
};

/// The liveliness of the robots of a mission of `robots` robots: 1 s, asserted every
/// 0.5 s, so that a killed agent is found gone within about a second; past
/// kMaxRobotsForShortLiveliness 10 s, asserted every 2 s: each assertion goes to every
/// robot_state reader (N^2 a period), and at step 0 of 200 agents on 2 cores 1 s leases
/// of live agents expired (docs/hosts.md).
inline LivelinessTiming robot_liveliness_for(int robots) {
  if (robots <= kMaxRobotsForShortLiveliness) return {};
  return {10.0, 2.0};
}

}  // namespace swarm
