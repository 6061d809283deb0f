#pragma once
/// Seeded random streams: every random draw of a run comes from a stream derived from
/// (scenario seed, robot id) or (scenario seed, world), so a lockstep run is a pure
/// function of scenario and seed.
#include <cstdint>
#include <random>

namespace swarm {

/// SplitMix64 finaliser: a bijective 64-bit mix.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31U);
}

using RandomStream = std::mt19937_64;

/// Stream id of the world's own randomness (placement, noise).
inline constexpr std::uint64_t kWorldStream = 0xFFFF'0000'0000'0001ULL;

/// Stream id of the draw of random failures (expand_random_failures).
inline constexpr std::uint64_t kFailureStream = 0xFFFF'0000'0000'0002ULL;

/// Independent stream for (seed, stream_id); stream_id is a robot id or kWorldStream.
inline RandomStream make_stream(std::uint64_t seed, std::uint64_t stream_id) {
  return RandomStream(splitmix64(splitmix64(seed) ^ splitmix64(stream_id + 0x5157ULL)));
}

}  // namespace swarm
