// SnapshotMailbox<T>: mapping publishes immutable, versioned snapshots of the local map; tracking takes the newest
// one at the start of each frame.
//
// Roles. One writer thread (mapping) calls Publish and CollectRetired; one reader thread (tracking) calls
// TakeLatest. published_version() may be called from anywhere.
//
// Ownership, the rules this type exists for:
//   - A published snapshot sits in one slot, std::atomic<Holder*> slot_, where a Holder is {shared_ptr, version}.
//     Publish installs its Holder with one slot_.exchange: publishing is literally an atomic swap. A snapshot the
//     reader never took comes back from that exchange and is freed by Publish, on the writer.
//   - TakeLatest takes the Holder with slot_.exchange(nullptr) and swaps shared_ptrs with it: the new snapshot
//     goes to *current, the reader's previous snapshot goes into the Holder, and the Holder goes back to the
//     writer through retire_, an SpscQueue<Holder*> (reader -> writer). The writer drains retire_ at the start
//     of every Publish (or in CollectRetired) and frees the snapshots there. So the reader never blocks, never
//     allocates and never frees: a swap of two shared_ptrs moves no reference count, and retire_ is a fixed ring.
//   - retire_ cannot fill while the writer keeps publishing (it drains before each exchange, and the reader takes
//     at most one Holder per exchange). If it is full anyway, the Holder waits in the reader-private pending_,
//     and while pending_ cannot be flushed TakeLatest returns false: the reader keeps its current snapshot for one
//     more frame rather than free anything or grow a list.
//   - The reader owns *current between calls. It may read through it freely and hold copies of it, but every copy
//     must be gone before the next TakeLatest: a copy outliving *current could become the last reference and free
//     the snapshot on the reader. At shutdown, drop *current after both threads have stopped (or accept one free
//     on the reader when latency no longer matters).
//   - Holders are recycled through the writer-private spare_ list, so after the first few frames Publish
//     allocates no Holder either; the snapshot itself is the caller's allocation.
//   - Destroying the mailbox (both threads stopped) frees everything it still holds: the slot, pending_, retire_.
//     Snapshots the writer keeps its own copies of are freed wherever the writer drops them.
//
// Memory ordering. The writer fills the Holder (snapshot pointer, version) before slot_.exchange(release); the
// reader's slot_.exchange(acquire) therefore sees the Holder and the snapshot it points to fully written, and the
// snapshot was fully built before Publish was called. Both exchanges are acq_rel so each side also sees what the
// other did to a Holder before giving it back. The return path is ordered by retire_'s release/acquire pair: the
// reader's last reads of a snapshot happen-before the writer frees it.
//
// Do not replace slot_ by std::atomic<std::shared_ptr<const T>>: libstdc++ implements it with an internal lock,
// and the reader would decrement (and possibly free) on the tracking core.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "kernels/common/status.h"
#include "runtime/pipeline/spsc_queue.h"

namespace attslam::pipeline {

template <typename T>
class SnapshotMailbox {
 public:
  static constexpr std::size_t kDefaultRetireCapacity = 8;

  // retire_capacity: slots of the reader -> writer return ring (>= 1; rounded up to a power of two).
  explicit SnapshotMailbox(std::size_t retire_capacity = kDefaultRetireCapacity) : retire_(retire_capacity) {
    // Every Holder is in exactly one place: slot_, the reader's hands or pending_, retire_, or spare_. Reserving
    // for all of them keeps spare_.push_back from ever reallocating.
    spare_.reserve(retire_.capacity() + 4);
  }
  ~SnapshotMailbox() {
    delete slot_.load(std::memory_order_acquire);
    delete pending_;
    Holder* retired = nullptr;
    while (retire_.TryPop(&retired)) delete retired;
  }
  SnapshotMailbox(const SnapshotMailbox&) = delete;
  SnapshotMailbox& operator=(const SnapshotMailbox&) = delete;

  // Writer. Frees what the reader has returned, then publishes `snapshot` (non-null; a programmer error
  // otherwise) as version published_version() + 1, and returns that version. A previous snapshot the reader never
  // took is freed here too.
  std::uint64_t Publish(std::shared_ptr<const T> snapshot) {
    ATTSLAM_CHECK(snapshot != nullptr);
    CollectRetired();
    std::unique_ptr<Holder> holder;
    if (spare_.empty()) {
      holder = std::make_unique<Holder>();
    } else {
      holder = std::move(spare_.back());
      spare_.pop_back();
    }
    const std::uint64_t version = ++last_version_;
    holder->snapshot = std::move(snapshot);
    holder->version = version;
    Holder* unconsumed = slot_.exchange(holder.release(), std::memory_order_acq_rel);
    if (unconsumed != nullptr) Recycle(unconsumed);
    published_version_.store(version, std::memory_order_release);
    return version;
  }

  // Writer. Frees the snapshots the reader has handed back; returns how many Holders came back. Publish calls
  // it; call it on its own to release memory early when the writer is idle.
  std::size_t CollectRetired() {
    std::size_t n = 0;
    Holder* retired = nullptr;
    while (retire_.TryPop(&retired)) {
      Recycle(retired);
      ++n;
    }
    return n;
  }

  // Reader. If a snapshot newer than the last one taken has been published, moves it into *current (handing
  // the previous *current back to the writer for destruction), stores its version in *version (if non-null) and
  // returns true. Otherwise returns false and leaves *current and *version untouched. Wait-free: two atomic
  // exchanges at most, a shared_ptr swap and a ring push; no allocation, no free, no lock.
  bool TakeLatest(std::shared_ptr<const T>* current, std::uint64_t* version = nullptr) {
    if (pending_ != nullptr) {
      Holder* retry = pending_;
      if (!retire_.TryPush(std::move(retry))) return false;  // writer has not drained: keep *current
      pending_ = nullptr;
    }
    Holder* holder = slot_.exchange(nullptr, std::memory_order_acq_rel);
    if (holder == nullptr) return false;
    holder->snapshot.swap(*current);
    if (version != nullptr) *version = holder->version;
    Holder* retired = holder;
    if (!retire_.TryPush(std::move(retired))) pending_ = holder;
    return true;
  }

  // Version of the newest Publish (0 before the first). Any thread.
  std::uint64_t published_version() const { return published_version_.load(std::memory_order_acquire); }

 private:
  struct Holder {
    std::shared_ptr<const T> snapshot;
    std::uint64_t version = 0;
  };

  // Writer: frees the Holder's snapshot (if this was the last reference) and keeps the Holder for reuse.
  void Recycle(Holder* holder) {
    holder->snapshot.reset();
    spare_.emplace_back(holder);
  }

  // Shared.
  alignas(kCacheLineBytes) std::atomic<Holder*> slot_{nullptr};
  std::atomic<std::uint64_t> published_version_{0};
  SpscQueue<Holder*> retire_;  // reader -> writer; has its own cache-line-aligned indices
  // Writer-private.
  alignas(kCacheLineBytes) std::uint64_t last_version_ = 0;
  std::vector<std::unique_ptr<Holder>> spare_;
  // Reader-private: a Holder retire_ had no room for.
  alignas(kCacheLineBytes) Holder* pending_ = nullptr;
};

}  // namespace attslam::pipeline
