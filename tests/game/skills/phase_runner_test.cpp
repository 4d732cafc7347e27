#include "game/skills/phase_runner.h"

#include <gtest/gtest.h>

namespace jenga::game {
namespace {

enum class P { kIdle, kA, kB, kDone };

TEST(PhaseRunner, LogsEachPhaseOnceWhenItBegins) {
  PhaseRunner<P> r(P::kIdle);
  EXPECT_EQ(r.phase(), P::kIdle);
  EXPECT_TRUE(r.log().empty());  // the initial phase is not logged
  EXPECT_TRUE(r.begin(P::kA, 1.0));
  EXPECT_TRUE(r.begin(P::kB, 2.0));
  EXPECT_EQ(r.phase(), P::kB);
  EXPECT_DOUBLE_EQ(r.start(), 2.0);
  ASSERT_EQ(r.log().size(), 2u);
  EXPECT_EQ(r.log()[0], std::make_pair(P::kA, 1.0));
  EXPECT_EQ(r.log()[1], std::make_pair(P::kB, 2.0));
}

TEST(PhaseRunner, APhasePlannedAgainIsTheSamePhaseWithANewClock) {
  PhaseRunner<P> r(P::kIdle);
  r.begin(P::kA, 1.0);
  EXPECT_FALSE(r.begin(P::kA, 1.5));
  EXPECT_DOUBLE_EQ(r.start(), 1.5);
  EXPECT_EQ(r.log().size(), 1u);
  r.restart(1.7);
  EXPECT_DOUBLE_EQ(r.start(), 1.7);
  EXPECT_EQ(r.log().size(), 1u);
}

TEST(PhaseRunner, EndingIsNeitherLoggedNorTimed) {
  PhaseRunner<P> r(P::kIdle);
  r.begin(P::kA, 1.0);
  r.end(P::kDone);
  EXPECT_EQ(r.phase(), P::kDone);
  EXPECT_DOUBLE_EQ(r.start(), 1.0);
  EXPECT_EQ(r.log().size(), 1u);
}

TEST(PhaseRunner, AWaitLastsUntilTheOtherArmRests) {
  PhaseRunner<P> r(P::kIdle);
  r.begin(P::kA, 1.0);
  EXPECT_FALSE(r.waiting());
  r.wait();
  EXPECT_TRUE(r.waiting());
  EXPECT_FALSE(r.wait_over(false));
  EXPECT_TRUE(r.waiting());
  // a change of phase does not end it: only the other arm's rest does
  r.begin(P::kB, 2.0);
  EXPECT_TRUE(r.waiting());
  EXPECT_TRUE(r.wait_over(true));
  EXPECT_FALSE(r.waiting());
}

TEST(PhaseRunner, WritesIntoTheLogItIsGiven) {
  PhaseRunner<P>::Log log;
  PhaseRunner<P> r(P::kIdle, &log);
  r.begin(P::kA, 0.5);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(&r.log(), &log);
}

}  // namespace
}  // namespace jenga::game
