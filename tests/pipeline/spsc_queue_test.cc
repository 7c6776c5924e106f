#include "runtime/pipeline/spsc_queue.h"
#include "tests/support/stress_count.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

namespace attslam::pipeline {

// Puts an empty queue's counters just before the 2^31 wrap, which would otherwise take 2^31 pushes to reach.
struct SpscQueueTestAccess {
  template <typename T>
  static void StartAt(SpscQueue<T>* q, std::uint32_t count) {
    ASSERT_EQ(q->size_approx(), 0u);
    q->tail_.store(count, std::memory_order_relaxed);
    q->head_.store(count, std::memory_order_relaxed);
    q->head_cache_ = count;
    q->tail_cache_ = count;
  }
};

namespace {

TEST(SpscQueue, CapacityRoundsUpToPowerOfTwo) {
  EXPECT_EQ(SpscQueue<int>(1).capacity(), 1u);
  EXPECT_EQ(SpscQueue<int>(2).capacity(), 2u);
  EXPECT_EQ(SpscQueue<int>(5).capacity(), 8u);
  EXPECT_EQ(SpscQueue<int>(8).capacity(), 8u);
  EXPECT_EQ(SpscQueue<int>(1000).capacity(), 1024u);
}

TEST(SpscQueue, FifoOrderAndTryPushFailsWhenFull) {
  SpscQueue<int> q(3);  // capacity 4
  ASSERT_EQ(q.capacity(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.TryPush(int{i}));
  EXPECT_EQ(q.size_approx(), 4u);
  EXPECT_FALSE(q.TryPush(99));
  EXPECT_EQ(q.size_approx(), 4u);

  int out = -1;
  ASSERT_TRUE(q.TryPop(&out));
  EXPECT_EQ(out, 0);
  ASSERT_TRUE(q.TryPop(&out));
  EXPECT_EQ(out, 1);
  EXPECT_EQ(q.size_approx(), 2u);
  EXPECT_TRUE(q.TryPush(4));
  EXPECT_TRUE(q.TryPush(5));
  EXPECT_FALSE(q.TryPush(6));

  std::vector<int> rest;
  while (q.TryPop(&out)) rest.push_back(out);
  EXPECT_EQ(rest, (std::vector<int>{2, 3, 4, 5}));
  EXPECT_EQ(q.size_approx(), 0u);
  out = -7;
  EXPECT_FALSE(q.TryPop(&out));
  EXPECT_EQ(out, -7);  // untouched on failure
}

TEST(SpscQueue, FailedTryPushDoesNotMoveFromItsArgument) {
  SpscQueue<std::unique_ptr<int>> q(1);
  EXPECT_TRUE(q.TryPush(std::make_unique<int>(1)));
  auto second = std::make_unique<int>(2);
  EXPECT_FALSE(q.TryPush(std::move(second)));
  ASSERT_NE(second, nullptr);
  EXPECT_EQ(*second, 2);
}

TEST(SpscQueue, CapacityOneAlternates) {
  SpscQueue<int> q(1);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(q.TryPush(int{i}));
    ASSERT_FALSE(q.TryPush(-1));
    int out = -1;
    ASSERT_TRUE(q.TryPop(&out));
    ASSERT_EQ(out, i);
    ASSERT_FALSE(q.TryPop(&out));
  }
}

TEST(SpscQueue, CountersWrapAt2To31) {
  SpscQueue<int> q(4);
  SpscQueueTestAccess::StartAt(&q, SpscQueue<int>::kCountMask - 5);  // 6 pushes before the wrap
  int next_pop = 0;
  for (int i = 0; i < 40; ++i) {
    ASSERT_TRUE(q.TryPush(int{i}));
    if (i % 4 == 3) {  // fill to capacity, then drain, across the wrap
      EXPECT_EQ(q.size_approx(), 4u);
      EXPECT_FALSE(q.TryPush(-1));
      int out = -1;
      while (q.TryPop(&out)) EXPECT_EQ(out, next_pop++);
    }
  }
  EXPECT_EQ(next_pop, 40);
  q.Close();
  int out = -1;
  EXPECT_FALSE(q.Pop(&out));
}

TEST(SpscQueue, CloseDrainsThenPopReturnsFalse) {
  SpscQueue<int> q(8);
  EXPECT_FALSE(q.is_closed());
  q.Push(10);
  q.Push(11);
  q.Push(12);
  q.Close();
  q.Close();  // idempotent
  EXPECT_TRUE(q.is_closed());
  EXPECT_EQ(q.size_approx(), 3u);
  int out = 0;
  ASSERT_TRUE(q.Pop(&out));
  EXPECT_EQ(out, 10);
  ASSERT_TRUE(q.TryPop(&out));
  EXPECT_EQ(out, 11);
  ASSERT_TRUE(q.Pop(&out));
  EXPECT_EQ(out, 12);
  out = -1;
  EXPECT_FALSE(q.Pop(&out));  // drained and closed: returns instead of waiting
  EXPECT_FALSE(q.Pop(&out));
  EXPECT_FALSE(q.TryPop(&out));
  EXPECT_EQ(out, -1);
}

TEST(SpscQueueDeathTest, PushAfterCloseAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  SpscQueue<int> q(2);
  q.Close();
  EXPECT_DEATH(q.Push(1), "check failed");
}

TEST(SpscQueue, BlockedPopWakesOnPushAndOnClose) {
  SpscQueue<int> q(2);
  std::vector<int> got;
  bool last_pop = true;
  std::thread consumer([&] {
    int v = 0;
    while (q.Pop(&v)) got.push_back(v);
    last_pop = false;
  });
  // The consumer may be asleep in tail_.wait for each of these; each push and the close must wake it.
  q.Push(7);
  std::this_thread::yield();
  q.Push(8);
  std::this_thread::yield();
  q.Close();
  consumer.join();
  EXPECT_EQ(got, (std::vector<int>{7, 8}));
  EXPECT_FALSE(last_pop);
}

// 1,000,000 sequence numbers through an 8-slot ring: both sides keep finding it full or empty and wait.
TEST(SpscQueue, TwoThreadStressKeepsOrderAndSum) {
  constexpr std::uint64_t kCount = attslam::testing::StressCount(1'000'000);
  SpscQueue<std::uint64_t> q(8);
  std::uint64_t received = 0, sum = 0, out_of_order = 0;
  std::thread consumer([&] {
    std::uint64_t v = 0;
    while (q.Pop(&v)) {
      if (v != received) ++out_of_order;
      ++received;
      sum += v;
    }
  });
  for (std::uint64_t i = 0; i < kCount; ++i) q.Push(std::uint64_t{i});
  q.Close();
  consumer.join();
  EXPECT_EQ(received, kCount);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(sum, kCount * (kCount - 1) / 2);
  EXPECT_EQ(q.size_approx(), 0u);
}

// Same, with the non-blocking calls on both sides (spinning with yield), through a 2-slot ring.
TEST(SpscQueue, TwoThreadStressWithTryCalls) {
  constexpr auto kCount = static_cast<std::uint32_t>(attslam::testing::StressCount(200'000));
  SpscQueue<std::uint32_t> q(2);
  std::uint32_t received = 0, out_of_order = 0;
  std::thread consumer([&] {
    std::uint32_t v = 0;
    while (received < kCount) {
      if (!q.TryPop(&v)) {
        std::this_thread::yield();
        continue;
      }
      if (v != received) ++out_of_order;
      ++received;
    }
  });
  for (std::uint32_t i = 0; i < kCount; ++i) {
    while (!q.TryPush(std::uint32_t{i})) std::this_thread::yield();
  }
  consumer.join();
  EXPECT_EQ(received, kCount);
  EXPECT_EQ(out_of_order, 0u);
}

// Counts constructions (including moves) and destructions of a payload, per id, into a log the test owns.
struct Log {
  explicit Log(int n) : destroyed(n, 0) {}
  int constructed = 0;
  std::vector<int> destroyed;
};
struct Payload {
  Payload(Log* l, int i) : log(l), id(i) { ++log->constructed; }
  ~Payload() { ++log->destroyed[id]; }
  Payload(const Payload&) = delete;
  Payload& operator=(const Payload&) = delete;
  Log* log;
  int id;
};

TEST(SpscQueue, MoveOnlyPayloadsDestroyedExactlyOnce) {
  Log log(6);
  std::unique_ptr<Payload> held;
  {
    SpscQueue<std::unique_ptr<Payload>> q(4);
    for (int i = 0; i < 4; ++i) ASSERT_TRUE(q.TryPush(std::make_unique<Payload>(&log, i)));
    auto extra = std::make_unique<Payload>(&log, 4);
    EXPECT_FALSE(q.TryPush(std::move(extra)));  // full: extra keeps its payload
    ASSERT_NE(extra, nullptr);

    ASSERT_TRUE(q.TryPop(&held));
    EXPECT_EQ(held->id, 0);
    ASSERT_TRUE(q.TryPop(&held));  // move-assigning over id 0 destroys it, once
    EXPECT_EQ(held->id, 1);
    EXPECT_EQ(log.destroyed, (std::vector<int>{1, 0, 0, 0, 0, 0}));

    EXPECT_TRUE(q.TryPush(std::move(extra)));
    EXPECT_EQ(extra, nullptr);
    q.Push(std::make_unique<Payload>(&log, 5));
    EXPECT_EQ(q.size_approx(), 4u);  // ids 2, 3, 4, 5
    EXPECT_EQ(log.constructed, 6);
    EXPECT_EQ(log.destroyed, (std::vector<int>{1, 0, 0, 0, 0, 0}));
  }  // the queue destroys what it still holds
  EXPECT_EQ(log.destroyed, (std::vector<int>{1, 0, 1, 1, 1, 1}));
  ASSERT_NE(held, nullptr);
  held.reset();
  EXPECT_EQ(log.constructed, 6);
  EXPECT_EQ(log.destroyed, (std::vector<int>{1, 1, 1, 1, 1, 1}));
}

// Move-only payloads crossing threads: every payload is destroyed exactly once, on the consumer.
TEST(SpscQueue, MoveOnlyPayloadsAcrossThreads) {
  constexpr int kN = static_cast<int>(attslam::testing::StressCount(50'000));
  Log log(kN);
  SpscQueue<std::unique_ptr<Payload>> q(16);
  int received = 0, out_of_order = 0;
  std::thread consumer([&] {
    std::unique_ptr<Payload> p;
    while (q.Pop(&p)) {
      if (p->id != received) ++out_of_order;
      ++received;
      p.reset();  // destroy on the consumer
    }
  });
  for (int i = 0; i < kN; ++i) q.Push(std::make_unique<Payload>(&log, i));
  q.Close();
  consumer.join();
  EXPECT_EQ(received, kN);
  EXPECT_EQ(out_of_order, 0);
  EXPECT_EQ(log.constructed, kN);
  int wrong = 0;
  for (int i = 0; i < kN; ++i) wrong += log.destroyed[i] != 1;
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace attslam::pipeline
