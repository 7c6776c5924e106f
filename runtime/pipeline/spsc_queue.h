// SpscQueue<T>: the bounded single-producer/single-consumer ring through which two pipeline stages pass messages.
//
// Roles. Exactly one producer thread calls TryPush/Push/Close and exactly one consumer thread calls TryPop/Pop;
// size_approx/capacity/is_closed may be called from anywhere. Nothing locks: every index has one writer.
//
// Indices. tail_ counts pushes and head_ counts pops, both modulo 2^31 (kCountMask); push number i lives in slot
// i & mask_. The capacity is a power of two <= 2^30, so it divides 2^31 and a count keeps its slot across the
// wrap, and size = (tail - head) mod 2^31 is in [0, capacity]. Bit 31 of tail_ is the closed flag: the end of the
// stream lives in the same word as the count, so one acquire load tells the consumer both how many elements there
// are and whether that is all of them, and Close wakes a consumer sleeping on tail_ by changing the very word it
// sleeps on. The words are 32 bits because that is the futex width: std::atomic<uint32_t>::wait sleeps on the
// word itself, where a 64-bit word would go through libstdc++'s shared proxy counter (an extra RMW per notify).
//
// Memory ordering, the whole protocol:
//   producer: construct the element in slot[tail];  tail_.store(tail + 1, release)
//   consumer: tail_.load(acquire) sees tail + 1  =>  the construction happens-before the consumer's read;
//             move the element out and destroy it;  head_.store(head + 1, release)
//   producer: head_.load(acquire) sees head + 1  =>  the destruction happens-before the slot is reused.
// Each side owns its own index (relaxed loads of it are exact) and keeps a cached copy of the other side's index
// (head_cache_ on the producer's cache line, tail_cache_ on the consumer's). The cache is refreshed only when it
// says full (producer) or empty (consumer), so in steady state the two cores exchange an index line once per lap
// of the ring, not once per element. The cached value can only be stale in the safe direction: the real head is
// >= head_cache_ (more free space), the real tail >= tail_cache_ (more elements).
//
// Blocking. Push and Pop spin for kSpinIterations, then sleep in std::atomic::wait on the other side's index;
// every index store is followed by notify_one. By [atomics.wait] a wait that observed the old value and blocked
// is unblocked by a notify that happens after a store of a new value, so no wakeup is lost, and no mutex or
// condition variable is involved (libstdc++ on Linux: futex on the word; notify_one with no sleeper is one load).
//
// Elements: T must be nothrow move-constructible and move-assignable. TryPush moves from its argument only when it
// succeeds. TryPop/Pop move-assign the element into *out and destroy it in the slot, on the consumer's thread.
// Elements still queued are destroyed with the queue. Storage is allocated once, at construction.
#pragma once

#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

#include "kernels/common/status.h"

namespace attslam::pipeline {

// The cache line of the x86-64 and Cortex-A cores we run on. Not std::hardware_destructive_interference_size:
// GCC warns that its value depends on -mtune, and the layout of a header type must not.
inline constexpr std::size_t kCacheLineBytes = 64;

// One pause of a spin-wait loop: tells the core (and its SMT sibling) that this is a busy wait.
inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield" ::: "memory");
#endif
}

struct SpscQueueTestAccess;  // tests/pipeline: starts the counters next to the 2^31 wrap

template <typename T>
class SpscQueue {
  static_assert(std::is_nothrow_move_constructible_v<T> && std::is_nothrow_move_assignable_v<T>,
                "SpscQueue elements are moved in and out without a way to report failure");

 public:
  static constexpr std::uint32_t kClosedBit = 0x80000000u;
  static constexpr std::uint32_t kCountMask = 0x7fffffffu;
  static constexpr std::size_t kMaxCapacity = std::size_t{1} << 30;
  // Busy polls before sleeping: 0.2 to 3 us depending on the core's pause latency, enough to catch a peer on the
  // other core that is in the middle of one push or pop, short enough not to burn the core when it is not.
  static constexpr int kSpinIterations = 64;

  // capacity is rounded up to a power of two; 1 <= capacity <= kMaxCapacity (a programmer error otherwise).
  explicit SpscQueue(std::size_t capacity) {
    ATTSLAM_CHECK(capacity >= 1 && capacity <= kMaxCapacity);
    mask_ = static_cast<std::uint32_t>(std::bit_ceil(capacity) - 1);
    slots_ = std::make_unique_for_overwrite<Slot[]>(std::size_t{mask_} + 1);
  }
  ~SpscQueue() {
    // Single-threaded by now: both sides are done.
    const std::uint32_t tail = tail_.load(std::memory_order_acquire) & kCountMask;
    for (std::uint32_t head = head_.load(std::memory_order_acquire); head != tail; head = (head + 1) & kCountMask) {
      std::destroy_at(Element(head));
    }
  }
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  // Producer. False, with `value` untouched, when the queue is full.
  bool TryPush(T&& value) {
    const std::uint32_t tail_word = tail_.load(std::memory_order_relaxed);
    ATTSLAM_CHECK((tail_word & kClosedBit) == 0);  // push after Close
    const std::uint32_t tail = tail_word;
    if (((tail - head_cache_) & kCountMask) > mask_) {
      head_cache_ = head_.load(std::memory_order_acquire);  // acquire: the consumer is done with the slot
      if (((tail - head_cache_) & kCountMask) > mask_) return false;
    }
    ::new (static_cast<void*>(slots_[tail & mask_].bytes)) T(std::move(value));
    tail_.store((tail + 1) & kCountMask, std::memory_order_release);  // release: publishes the element
    tail_.notify_one();
    return true;
  }

  // Producer. Waits (spin, then std::atomic::wait) while the queue is full. Never returns if the consumer is gone:
  // stop the producer before the consumer.
  void Push(T&& value) {
    while (!TryPush(std::move(value))) {  // a failed TryPush leaves value intact
      WaitForSpace();
    }
  }

  // Producer: end of stream. Pop returns false once the queue is drained. Idempotent; Push after it aborts.
  void Close() {
    const std::uint32_t tail_word = tail_.load(std::memory_order_relaxed);
    if (tail_word & kClosedBit) return;
    tail_.store(tail_word | kClosedBit, std::memory_order_release);  // release: orders it after the last push
    tail_.notify_one();
  }

  // Consumer. False, with *out untouched, when the queue is empty (closed or not).
  bool TryPop(T* out) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire) & kCountMask;  // acquire: the element is constructed
      if (head == tail_cache_) return false;
    }
    T* slot = Element(head);
    *out = std::move(*slot);
    std::destroy_at(slot);
    head_.store((head + 1) & kCountMask, std::memory_order_release);  // release: the slot is free for reuse
    head_.notify_one();
    return true;
  }

  // Consumer. Waits while the queue is empty and open; false once it is closed and drained.
  bool Pop(T* out) {
    for (;;) {
      if (TryPop(out)) return true;
      // Empty as of this load; the acquire pairs with Close's release store.
      const std::uint32_t tail_word = tail_.load(std::memory_order_acquire);
      if ((tail_word & kCountMask) != head_.load(std::memory_order_relaxed)) continue;  // one arrived meanwhile
      if (tail_word & kClosedBit) return false;  // the count in a closed word is final
      if (!SpinWhileEqual(tail_, tail_word)) tail_.wait(tail_word, std::memory_order_acquire);
    }
  }

  // Elements queued, as seen at some instant during the call; exact when the other side is idle.
  std::size_t size_approx() const {
    const std::uint32_t head = head_.load(std::memory_order_acquire);
    const std::uint32_t tail = tail_.load(std::memory_order_acquire) & kCountMask;
    const std::uint32_t size = (tail - head) & kCountMask;
    // head is read first, so tail >= head; pops and pushes between the two loads can make size exceed capacity.
    return size > mask_ ? std::size_t{mask_} + 1 : size;
  }
  std::size_t capacity() const { return std::size_t{mask_} + 1; }
  bool is_closed() const { return (tail_.load(std::memory_order_acquire) & kClosedBit) != 0; }

 private:
  friend struct SpscQueueTestAccess;

  struct Slot {
    alignas(T) unsigned char bytes[sizeof(T)];
  };

  // The element of push number `count`, which must be in the queue.
  T* Element(std::uint32_t count) { return std::launder(reinterpret_cast<T*>(slots_[count & mask_].bytes)); }

  // True when `word` changed while spinning, false when the caller should sleep on it.
  static bool SpinWhileEqual(const std::atomic<std::uint32_t>& word, std::uint32_t seen) {
    for (int i = 0; i < kSpinIterations; ++i) {
      CpuRelax();
      if (word.load(std::memory_order_relaxed) != seen) return true;
    }
    return false;
  }

  // Producer: returns once the queue has had a free slot (or a spurious wake); the caller retries TryPush.
  void WaitForSpace() {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = head_.load(std::memory_order_acquire);
    if (((tail - head) & kCountMask) <= mask_) return;
    if (!SpinWhileEqual(head_, head)) head_.wait(head, std::memory_order_acquire);
  }

  // Producer's line: its index and its view of the consumer's.
  alignas(kCacheLineBytes) std::atomic<std::uint32_t> tail_{0};
  std::uint32_t head_cache_ = 0;
  // Consumer's line.
  alignas(kCacheLineBytes) std::atomic<std::uint32_t> head_{0};
  std::uint32_t tail_cache_ = 0;
  // Read-only after construction, shared by both; on its own line so index stores do not invalidate it.
  alignas(kCacheLineBytes) std::uint32_t mask_ = 0;
  std::unique_ptr<Slot[]> slots_;
};

}  // namespace attslam::pipeline
