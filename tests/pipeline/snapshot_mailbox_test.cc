#include "runtime/pipeline/snapshot_mailbox.h"
#include "tests/support/stress_count.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <thread>
#include <vector>

// Allocation counters per thread, to check that the reader neither allocates nor frees. Replacing the global
// operator new/delete is the only hook C++ offers, hence the thread_local state (test instrumentation only).
namespace {
thread_local std::size_t t_allocations = 0;
thread_local std::size_t t_frees = 0;

void* CountedAlloc(std::size_t n) {
  ++t_allocations;
  void* p = std::malloc(n != 0 ? n : 1);
  if (p == nullptr) std::abort();
  return p;
}
void CountedFree(void* p) {
  if (p != nullptr) ++t_frees;
  std::free(p);
}
}  // namespace

// The array forms forward to these in libstdc++; the aligned forms are unused here.
void* operator new(std::size_t n) {
  return CountedAlloc(n);
}
void operator delete(void* p) noexcept {
  CountedFree(p);
}
void operator delete(void* p, std::size_t) noexcept {
  CountedFree(p);
}

namespace attslam::pipeline {
namespace {

// Who freed each version, and how often. Index = version.
struct DestructionLog {
  explicit DestructionLog(std::size_t max_version) : count(max_version + 1), thread(max_version + 1) {}
  std::vector<std::atomic<int>> count;
  std::vector<std::thread::id> thread;
};

constexpr std::size_t kPayloadSize = 128;

std::uint32_t PayloadValue(std::uint64_t version, std::size_t i) {
  std::uint64_t z = version * 0x9e3779b97f4a7c15ull + i;  // splitmix64 finaliser: distinct per (version, i)
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return static_cast<std::uint32_t>(z ^ (z >> 31));
}

// Position-weighted, so a torn or reordered payload does not sum to the same value.
std::uint64_t Checksum(const std::vector<std::uint32_t>& payload) {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < payload.size(); ++i) sum += (i + 1) * std::uint64_t{payload[i]};
  return sum;
}

struct Snapshot {
  Snapshot(std::uint64_t v, DestructionLog* l) : version(v), payload(kPayloadSize), log(l) {
    for (std::size_t i = 0; i < kPayloadSize; ++i) payload[i] = PayloadValue(v, i);
    checksum = Checksum(payload);
  }
  ~Snapshot() {
    log->count[version].fetch_add(1, std::memory_order_relaxed);
    log->thread[version] = std::this_thread::get_id();
  }
  Snapshot(const Snapshot&) = delete;
  Snapshot& operator=(const Snapshot&) = delete;

  std::uint64_t version;
  std::vector<std::uint32_t> payload;
  std::uint64_t checksum = 0;
  DestructionLog* log;
};

std::shared_ptr<const Snapshot> Make(std::uint64_t version, DestructionLog* log) {
  return std::make_shared<Snapshot>(version, log);
}

int Freed(const DestructionLog& log, std::uint64_t version) {
  return log.count[version].load();
}

TEST(SnapshotMailbox, EmptyMailboxHasNothingToTake) {
  SnapshotMailbox<Snapshot> mailbox;
  std::shared_ptr<const Snapshot> current;
  std::uint64_t version = 77;
  EXPECT_FALSE(mailbox.TakeLatest(&current, &version));
  EXPECT_EQ(current, nullptr);
  EXPECT_EQ(version, 77u);
  EXPECT_EQ(mailbox.published_version(), 0u);
  EXPECT_EQ(mailbox.CollectRetired(), 0u);
}

TEST(SnapshotMailbox, TakesNewestAndFreesOnTheWriterSide) {
  DestructionLog log(5);
  SnapshotMailbox<Snapshot> mailbox;
  std::shared_ptr<const Snapshot> current;
  std::uint64_t version = 0;

  EXPECT_EQ(mailbox.Publish(Make(1, &log)), 1u);
  EXPECT_EQ(mailbox.Publish(Make(2, &log)), 2u);
  EXPECT_EQ(mailbox.Publish(Make(3, &log)), 3u);
  EXPECT_EQ(mailbox.published_version(), 3u);
  // 1 and 2 were never taken: each Publish freed the one it replaced.
  EXPECT_EQ(Freed(log, 1), 1);
  EXPECT_EQ(Freed(log, 2), 1);
  EXPECT_EQ(Freed(log, 3), 0);

  ASSERT_TRUE(mailbox.TakeLatest(&current, &version));
  EXPECT_EQ(version, 3u);
  ASSERT_NE(current, nullptr);
  EXPECT_EQ(current->version, 3u);
  EXPECT_FALSE(mailbox.TakeLatest(&current, &version));  // nothing newer: keep 3
  EXPECT_EQ(current->version, 3u);

  EXPECT_EQ(mailbox.Publish(Make(4, &log)), 4u);
  ASSERT_TRUE(mailbox.TakeLatest(&current, &version));
  EXPECT_EQ(version, 4u);
  EXPECT_EQ(current->version, 4u);
  EXPECT_EQ(Freed(log, 3), 0);  // handed back, not freed by the reader
  EXPECT_EQ(mailbox.Publish(Make(5, &log)), 5u);
  EXPECT_EQ(Freed(log, 3), 1);  // freed by the Publish that drained it
  EXPECT_EQ(Freed(log, 4), 0);  // still the reader's

  ASSERT_TRUE(mailbox.TakeLatest(&current, &version));
  EXPECT_EQ(current->version, 5u);
  EXPECT_EQ(mailbox.CollectRetired(), 1u);  // the writer frees 4 without publishing
  EXPECT_EQ(Freed(log, 4), 1);
  EXPECT_EQ(Freed(log, 5), 0);
  current.reset();
  for (std::uint64_t v = 1; v <= 5; ++v) EXPECT_EQ(Freed(log, v), 1) << "version " << v;
}

TEST(SnapshotMailbox, DestructionFreesTheSlot) {
  DestructionLog log(2);
  std::shared_ptr<const Snapshot> current;
  {
    SnapshotMailbox<Snapshot> mailbox;
    mailbox.Publish(Make(1, &log));
    ASSERT_TRUE(mailbox.TakeLatest(&current));
    mailbox.Publish(Make(2, &log));  // never taken
  }
  EXPECT_EQ(Freed(log, 2), 1);
  EXPECT_EQ(Freed(log, 1), 0);  // the reader's own
  current.reset();
  EXPECT_EQ(Freed(log, 1), 1);
}

TEST(SnapshotMailbox, DestructionFreesWhatTheReaderHandedBack) {
  DestructionLog log(2);
  std::shared_ptr<const Snapshot> current;
  {
    SnapshotMailbox<Snapshot> mailbox(1);
    mailbox.Publish(Make(1, &log));
    ASSERT_TRUE(mailbox.TakeLatest(&current));
    mailbox.Publish(Make(2, &log));
    ASSERT_TRUE(mailbox.TakeLatest(&current));  // 1 goes back through the retire ring, undrained
    EXPECT_EQ(Freed(log, 1), 0);
  }
  EXPECT_EQ(Freed(log, 1), 1);
  EXPECT_EQ(Freed(log, 2), 0);
  current.reset();
  EXPECT_EQ(Freed(log, 2), 1);
}

struct StressResult {
  std::uint64_t takes = 0, last_version = 0, not_increasing = 0, version_mismatch = 0, corrupt = 0;
  std::size_t reader_allocations = 0, reader_frees = 0;
  std::uint64_t writer_wrong_version = 0;
};

// The writer runs at most kMaxLead versions ahead of the newest one the reader has taken, so the two really
// overlap (without it the writer can finish before the reader is scheduled) and the reader must take at least
// count / kMaxLead snapshots. The lead counter is relaxed: it adds no happens-before edge that could hide a race.
constexpr std::uint64_t kMaxLead = 8;

// A writer publishes `count` snapshots while a reader takes and verifies them.
void RunStress(std::size_t retire_capacity, std::uint64_t count, DestructionLog* log, StressResult* r,
               std::thread::id* reader_id) {
  std::shared_ptr<const Snapshot> current;  // the reader's; dropped on this (main) thread after the join
  {
    SnapshotMailbox<Snapshot> mailbox(retire_capacity);
    std::atomic<std::uint64_t> reader_progress{0};
    std::thread reader([&] {
      *reader_id = std::this_thread::get_id();
      const std::size_t allocations0 = t_allocations, frees0 = t_frees;
      while (r->last_version < count) {
        std::uint64_t version = 0;
        if (!mailbox.TakeLatest(&current, &version)) {
          CpuRelax();
          continue;
        }
        ++r->takes;
        if (version <= r->last_version) ++r->not_increasing;
        if (current->version != version) ++r->version_mismatch;
        if (current->payload.size() != kPayloadSize || Checksum(current->payload) != current->checksum) ++r->corrupt;
        r->last_version = version;
        reader_progress.store(version, std::memory_order_relaxed);
      }
      r->reader_allocations = t_allocations - allocations0;
      r->reader_frees = t_frees - frees0;
    });
    std::thread writer([&] {
      for (std::uint64_t v = 1; v <= count; ++v) {
        while (v > reader_progress.load(std::memory_order_relaxed) + kMaxLead) std::this_thread::yield();
        if (mailbox.Publish(Make(v, log)) != v) ++r->writer_wrong_version;
        if (mailbox.published_version() != v) ++r->writer_wrong_version;
      }
    });
    writer.join();
    reader.join();
    EXPECT_EQ(mailbox.published_version(), count);
  }  // the mailbox frees what the reader handed back last
  ASSERT_NE(current, nullptr);
  EXPECT_EQ(current->version, count);
  current.reset();
}

void CheckStress(std::size_t retire_capacity) {
  constexpr std::uint64_t kCount = attslam::testing::StressCount(100'000);
  DestructionLog log(kCount);
  StressResult r;
  std::thread::id reader_id;
  RunStress(retire_capacity, kCount, &log, &r, &reader_id);

  EXPECT_EQ(r.writer_wrong_version, 0u);
  EXPECT_GE(r.takes, kCount / kMaxLead);
  EXPECT_EQ(r.last_version, kCount);  // the reader always gets the last one eventually
  EXPECT_EQ(r.not_increasing, 0u);
  EXPECT_EQ(r.version_mismatch, 0u);
  EXPECT_EQ(r.corrupt, 0u);
  EXPECT_EQ(r.reader_allocations, 0u);
  EXPECT_EQ(r.reader_frees, 0u);
  std::uint64_t not_once = 0, on_reader = 0;
  for (std::uint64_t v = 1; v <= kCount; ++v) {
    not_once += Freed(log, v) != 1;
    on_reader += log.thread[v] == reader_id;
  }
  EXPECT_EQ(not_once, 0u);
  EXPECT_EQ(on_reader, 0u);
  ::testing::Test::RecordProperty("takes", std::to_string(r.takes));
}

TEST(SnapshotMailbox, StressWriterAndReader) {
  CheckStress(SnapshotMailbox<Snapshot>::kDefaultRetireCapacity);
}

// A one-slot retire ring fills whenever the reader returns two Holders between drains: exercises pending_.
TEST(SnapshotMailbox, StressWithOneSlotRetireRing) {
  CheckStress(1);
}

}  // namespace
}  // namespace attslam::pipeline
