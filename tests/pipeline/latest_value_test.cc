// LatestValue: the consumer sees exactly the newest published value, never a slot the producer is writing, and a
// value stays put between two TakeLatest calls. The stress test runs under the tsan preset too.
#include "runtime/pipeline/latest_value.h"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

namespace attslam::pipeline {
namespace {

TEST(LatestValue, NothingBeforeTheFirstPublish) {
  LatestValue<int> v;
  EXPECT_EQ(v.TakeLatest(), nullptr);
}

TEST(LatestValue, TheConsumerGetsTheNewestAndKeepsItUntilSomethingNewer) {
  LatestValue<int> v;
  v.back() = 1;
  v.Publish();
  v.back() = 2;
  v.Publish();  // 1 was never taken: superseded
  const int* a = v.TakeLatest();
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(*a, 2);
  // Nothing new: the same slot, unchanged, even while the producer writes its next value.
  v.back() = 3;
  EXPECT_EQ(v.TakeLatest(), a);
  EXPECT_EQ(*a, 2);
  v.Publish();
  const int* b = v.TakeLatest();
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(*b, 3);
  EXPECT_NE(b, a);
}

TEST(LatestValue, TheProducerNeverWritesTheConsumersSlot) {
  LatestValue<int> v;
  v.back() = 10;
  v.Publish();
  const int* held = v.TakeLatest();
  ASSERT_NE(held, nullptr);
  // Three more publishes cycle the other two slots; the held one must never be handed to the producer.
  for (int i = 11; i < 20; ++i) {
    EXPECT_NE(&v.back(), held);
    v.back() = i;
    v.Publish();
    EXPECT_EQ(*held, 10);
  }
  const int* newest = v.TakeLatest();
  ASSERT_NE(newest, nullptr);
  EXPECT_EQ(*newest, 19);
}

// Each value is a block of equal words; a torn read (a slot written while read) would show unequal words. The
// consumer must also see the sequence numbers never go back.
TEST(LatestValue, TwoThreadStressSeesWholeValuesInOrder) {
  struct Block {
    std::array<std::uint64_t, 64> words{};
  };
  LatestValue<Block> v;
  constexpr std::uint64_t kValues = 200000;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t n = 1; n <= kValues; ++n) {
      v.back().words.fill(n);
      v.Publish();
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t last = 0;
  std::uint64_t distinct = 0;
  bool torn = false, backwards = false;
  while (true) {
    const bool finished = done.load(std::memory_order_acquire);
    if (const Block* b = v.TakeLatest()) {
      const std::uint64_t n = b->words[0];
      for (const std::uint64_t w : b->words) torn |= (w != n);
      backwards |= (n < last);
      if (n != last) ++distinct;
      last = n;
    }
    if (finished) break;
  }
  producer.join();
  EXPECT_FALSE(torn);
  EXPECT_FALSE(backwards);
  const Block* last_block = v.TakeLatest();
  ASSERT_NE(last_block, nullptr);
  EXPECT_EQ(last_block->words[0], kValues);  // the last one published is what stays
  EXPECT_GE(distinct, 1u);
}

}  // namespace
}  // namespace attslam::pipeline
