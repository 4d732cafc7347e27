// The hubs wake their waiters: a waiter with a long timeout returns soon
// after the change it waits for (add_viewer, publish, close), never at its
// timeout. A lost wake-up (the change and its notify landing between the
// waiter's predicate check and its sleep) shows as a wait that lasts the
// whole timeout; each case runs many rounds with the change made the moment
// the waiter is about to wait, where that window is.
#include "web/hub.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <thread>

namespace jenga::web {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// a waiter sleeps at most this long; a woken one returns far sooner
constexpr milliseconds kLongTimeout(8000);
// a woken waiter returns within this (generous for a loaded 2-core machine;
// still a fraction of kLongTimeout, so a lost wake-up cannot pass)
constexpr milliseconds kWokenWithin(3000);
constexpr int kRounds = 300;

// runs `wait` on a thread (it returns whether it saw the change) and `wake`
// here as soon as the waiter is about to wait; every round's waiter must
// return true, well before its timeout
void expect_woken(const std::function<bool()>& wait, const std::function<void()>& wake) {
  std::atomic<bool> about_to_wait{false};
  bool saw = false;
  Clock::duration took{};
  std::thread waiter([&] {
    about_to_wait = true;
    const auto t0 = Clock::now();
    saw = wait();
    took = Clock::now() - t0;
  });
  while (!about_to_wait) std::this_thread::yield();
  wake();
  waiter.join();
  EXPECT_TRUE(saw);
  EXPECT_LT(took, kWokenWithin) << "the waiter slept through the change (lost wake-up)";
}

TEST(FrameHub, AddViewerWakesAWaiter) {
  for (int i = 0; i < kRounds && !HasFailure(); ++i) {
    FrameHub hub;
    expect_woken([&] { return hub.wait_for_viewer(kLongTimeout); }, [&] { hub.add_viewer(); });
    EXPECT_EQ(hub.viewers(), 1);
  }
}

TEST(FrameHub, CloseWakesAViewerWaiter) {
  for (int i = 0; i < kRounds && !HasFailure(); ++i) {
    FrameHub hub;
    // false: closed, nobody watches; the point is that it returns now
    expect_woken([&] { return !hub.wait_for_viewer(kLongTimeout) && hub.closed(); },
                 [&] { hub.close(); });
  }
}

TEST(FrameHub, CloseWakesAFrameWaiter) {
  for (int i = 0; i < kRounds && !HasFailure(); ++i) {
    FrameHub hub;
    expect_woken([&] { return hub.wait_newer(0, kLongTimeout) == nullptr && hub.closed(); },
                 [&] { hub.close(); });
  }
}

TEST(FrameHub, PublishWakesAFrameWaiter) {
  for (int i = 0; i < kRounds && !HasFailure(); ++i) {
    FrameHub hub;
    auto frame = std::make_shared<Frame>();
    frame->seq = 1;
    expect_woken(
        [&] {
          const auto f = hub.wait_newer(0, kLongTimeout);
          return f && f->seq == 1;
        },
        [&] { hub.publish(frame); });
  }
}

TEST(FrameHub, WaitForViewerTimesOutWhenNobodyComes) {
  FrameHub hub;
  const auto t0 = Clock::now();
  EXPECT_FALSE(hub.wait_for_viewer(milliseconds(20)));
  EXPECT_GE(Clock::now() - t0, milliseconds(20));
}

TEST(EventHub, CloseWakesAWaiter) {
  for (int i = 0; i < kRounds && !HasFailure(); ++i) {
    EventHub hub;
    expect_woken([&] { return hub.wait_after(0, kLongTimeout).empty() && hub.closed(); },
                 [&] { hub.close(); });
  }
}

TEST(EventHub, PublishWakesAWaiter) {
  for (int i = 0; i < kRounds && !HasFailure(); ++i) {
    EventHub hub;
    expect_woken(
        [&] {
          const auto events = hub.wait_after(0, kLongTimeout);
          return events.size() == 1 && events[0].type == "state";
        },
        [&] { hub.publish("state", "{}"); });
  }
}

}  // namespace
}  // namespace jenga::web
