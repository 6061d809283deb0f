#pragma once
/// Clock readings as seconds (double), the unit the wall-clock parts count time in.
#include <chrono>

namespace swarm {

/// `t` in s since the steady clock's epoch (every process of a host shares it).
inline double seconds_of(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

/// Now on the steady clock (s).
inline double steady_now_s() { return seconds_of(std::chrono::steady_clock::now()); }

/// Now on the system clock (s since 1970): the clock of DDS source timestamps.
inline double system_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace swarm
