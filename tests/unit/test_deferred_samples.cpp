// DeferredSamples (agent/deferred_samples.hpp): a peer's samples beyond the agent's
// horizon wait, are handed on in the order they came once it reaches them, and are
// refused with the reason when too many wait or when the run ends before.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "agent/deferred_samples.hpp"

namespace swarm {
namespace {

TEST(DeferredSamples, ReleasesInArrivalOrderOnlyWhatTheHorizonReached) {
  DeferredSamples<int> d;
  EXPECT_TRUE(d.empty());
  EXPECT_EQ(d.hold(30, 3, 30, 10), "");
  EXPECT_EQ(d.hold(20, 2, 20, 10), "");
  EXPECT_EQ(d.hold(40, 4, 40, 10), "");
  std::vector<int> taken;
  std::vector<std::string> refused;
  const auto take = [&](int v) { taken.push_back(v); };
  const auto refuse = [&](const std::string& why) { refused.push_back(why); };
  d.release_up_to(19, take, refuse);
  EXPECT_TRUE(taken.empty());
  d.release_up_to(30, take, refuse);
  EXPECT_EQ(taken, (std::vector<int>{30, 20}));  // as they came, not by step
  EXPECT_FALSE(d.empty());
  d.release_up_to(40, take, refuse);
  EXPECT_EQ(taken, (std::vector<int>{30, 20, 40}));
  EXPECT_TRUE(d.empty());
  EXPECT_TRUE(refused.empty());
}

TEST(DeferredSamples, RefusesPastItsLimitNamingTheSampleAndTheHorizon) {
  DeferredSamples<int> d;
  for (std::size_t i = 0; i < kMaxDeferredSamples; ++i) ASSERT_EQ(d.hold(1, 0, 100, 10), "");
  EXPECT_EQ(d.hold(2, 5, 77, 10), "step 77 of robot 5 lies beyond step 10");
}

TEST(DeferredSamples, RefusesWhatStillWaitsAtTheEnd) {
  DeferredSamples<int> d;
  ASSERT_EQ(d.hold(1, 1, 1000000000, 10), "");
  std::vector<std::string> refused;
  d.refuse_all(500, [&](const std::string& why) { refused.push_back(why); });
  EXPECT_EQ(refused, (std::vector<std::string>{"step 1000000000 of robot 1 still lies beyond the run's last step 500"}));
  EXPECT_TRUE(d.empty());
}

}  // namespace
}  // namespace swarm
