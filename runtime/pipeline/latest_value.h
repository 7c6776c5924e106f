// LatestValue<T>: a producer stage hands its newest result to a consumer stage that only ever wants the newest one
// (the saliency stage's maps to tracking). A triple buffer: no lock, no allocation after construction, and neither
// side ever waits for the other.
//
// Three slots. The producer owns one (back), the consumer owns one (front), and the third (middle) sits in the
// atomic word middle_ together with a "fresh" bit:
//   producer  writes into back(), then Publish(): middle_.exchange(back | fresh) — the written slot becomes the
//             middle one and the previous middle slot (stale or never taken) becomes the new back.
//   consumer  TakeLatest(): if the fresh bit is set, middle_.exchange(front) — the newest slot becomes front and
//             the old front goes back into the middle, not fresh. Without the bit the front slot stays.
// Each slot has exactly one owner at any time, so the producer never writes a slot the consumer reads. Memory
// ordering: Publish's exchange is a release (the slot's contents happen-before it) and TakeLatest's an acquire
// (so the consumer sees them); both are acq_rel because each side also hands a slot back to the other.
//
// Roles: one producer thread calls back() and Publish(); one consumer thread calls TakeLatest() and front().
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace attslam::pipeline {

template <typename T>
class LatestValue {
 public:
  LatestValue() = default;
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  // Producer: the slot to fill next. It keeps its contents from the last time it was used (reuse its buffers).
  T& back() { return slots_[back_]; }
  // Producer: back() becomes the newest value.
  void Publish() { back_ = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel) & kSlot; }

  // Consumer: the newest published value, or null before the first Publish. The pointer stays valid, and its
  // value unchanged, until the consumer's next TakeLatest.
  const T* TakeLatest() {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) != 0) {
      front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kSlot;
      has_front_ = true;
    }
    return has_front_ ? &slots_[front_] : nullptr;
  }

 private:
  static constexpr std::uint8_t kSlot = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;

  std::array<T, 3> slots_{};
  std::uint8_t back_ = 0;   // producer only
  std::uint8_t front_ = 1;  // consumer only
  bool has_front_ = false;  // consumer only
  std::atomic<std::uint8_t> middle_{2};
};

}  // namespace attslam::pipeline
