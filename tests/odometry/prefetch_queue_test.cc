// The odometry's frame prefetching (odometry/prefetch_queue.h): order, the bound on how far the
// worker runs ahead, errors delivered in order, and a consumer that stops early.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "odometry/prefetch_queue.h"

namespace codedvo::odometry {
namespace {

TEST(PrefetchQueueTest, GivesEveryItemInOrder) {
  PrefetchQueue<int> queue(
      100, 4, [](size_t i) { return static_cast<int>(i * i); }, true);
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(queue.Next(), i * i);
}

// Waits up to 10 s for made to reach n; then gives the worker 50 ms to overshoot.
int SettledAt(const std::atomic<int>& made, int n) {
  for (int waited = 0; made.load() < n && waited < 10000; ++waited)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return made.load();
}

// With the consumer away, the worker makes depth items and waits; each item taken lets it
// make one more.
TEST(PrefetchQueueTest, RunsAtMostDepthAhead) {
  std::atomic<int> made{0};
  PrefetchQueue<int> queue(
      50, 3,
      [&](size_t i) {
        ++made;
        return static_cast<int>(i);
      },
      true);
  EXPECT_EQ(SettledAt(made, 3), 3);
  EXPECT_EQ(queue.Next(), 0);
  EXPECT_EQ(SettledAt(made, 4), 4);
}

// An error for item 5 arrives after items 0-4, as the same loop without prefetching would
// raise it. Items claimed before it failed (by the worker or the consumer, within the depth of
// 8 ahead of the consumer) may have been made; none is claimed after.
TEST(PrefetchQueueTest, AnErrorArrivesInItsPlace) {
  std::atomic<int> made{0};
  PrefetchQueue<int> queue(
      10, 8,
      [&](size_t i) {
        ++made;
        if (i == 5) throw std::runtime_error("frame 5: unreadable");
        return static_cast<int>(i);
      },
      true);
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(queue.Next(), i);
  try {
    queue.Next();
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "frame 5: unreadable");
  }
  EXPECT_GE(made.load(), 6);
  EXPECT_LE(made.load(), 5 + 8);
  const int after = made.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(made.load(), after);
}

// Without a worker the consumer makes each item when it asks for it.
TEST(PrefetchQueueTest, WithoutAWorkerTheConsumerMakesEachItemInTurn) {
  std::vector<size_t> order;
  PrefetchQueue<int> queue(
      5, 3,
      [&](size_t i) {
        order.push_back(i);
        return static_cast<int>(i) + 10;
      },
      false);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(queue.Next(), i + 10);
    EXPECT_EQ(order.size(), static_cast<size_t>(i) + 1);
  }
}

// A slow item does not stall the consumer's helping: every item is made exactly once, by one
// thread or the other, and handed out in order.
TEST(PrefetchQueueTest, SlowItemsAreMadeOnceAndHandedOutInOrder) {
  std::mutex mutex;
  std::map<size_t, int> made;
  PrefetchQueue<int> queue(
      40, 6,
      [&](size_t i) {
        if (i % 7 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        std::lock_guard<std::mutex> lock(mutex);
        ++made[i];
        return static_cast<int>(3 * i);
      },
      true);
  for (int i = 0; i < 40; ++i)
    EXPECT_EQ(queue.Next(), 3 * i);
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(made.size(), 40u);
  for (const auto& [i, count] : made)
    EXPECT_EQ(count, 1) << "item " << i;
}

// Destroying the queue with items left stops the worker (the destructor returns).
TEST(PrefetchQueueTest, StopsWhenTheConsumerLeavesEarly) {
  std::atomic<int> made{0};
  {
    PrefetchQueue<int> queue(
        1000, 2,
        [&](size_t i) {
          ++made;
          return static_cast<int>(i);
        },
        true);
    EXPECT_EQ(queue.Next(), 0);
  }
  EXPECT_LE(made.load(), 4);
}

}  // namespace
}  // namespace codedvo::odometry
