// The Waker of the DDS nodes: a waiter sleeps until as many samples came as it asked for.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "idl/dds/dds_node.hpp"

namespace swarm::dds {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

TEST(Waker, SleepsUntilAsManySamplesCameAsAskedFor) {
  Waker waker;
  const auto seen = waker.generation();
  waker.notify(2);  // 2 of the 3 asked for: not enough
  const auto t0 = Clock::now();
  EXPECT_FALSE(waker.wait_after(seen, t0 + milliseconds(30), 3));
  EXPECT_GE(Clock::now() - t0, milliseconds(30));
  waker.notify(1);
  EXPECT_TRUE(waker.wait_after(seen, Clock::now() + milliseconds(30), 3));
}

TEST(Waker, SamplesFromAnotherThreadWakeTheWaiterOnceEnoughCame) {
  Waker waker;
  const auto seen = waker.generation();
  std::thread sender([&] {
    for (int i = 0; i < 5; ++i) {
      std::this_thread::sleep_for(milliseconds(2));
      waker.notify();
    }
  });
  const bool woken = waker.wait_after(seen, Clock::now() + std::chrono::seconds(5), 5);
  sender.join();
  EXPECT_TRUE(woken);
  EXPECT_EQ(waker.generation() - seen, 5u);
}

TEST(Waker, AStatusChangeWakesTheWaiterWhateverItAskedFor) {
  Waker waker;
  const auto seen = waker.generation();
  waker.notify_now();  // e.g. a peer's liveliness changed: one event, not 29 samples
  EXPECT_TRUE(waker.wait_after(seen, Clock::now() + std::chrono::seconds(5), 29));
  // Handled: the next wait again needs its samples.
  EXPECT_FALSE(waker.wait_after(waker.generation(), Clock::now() + milliseconds(20), 1));
}

}  // namespace
}  // namespace swarm::dds
