// Counting operator new in a test binary, to assert that a warm hot path allocates nothing.
//
// Include this header in exactly ONE source file of a test executable: it defines the replacement global
// operator new / delete (a program may have one). Arm the counter around the code under test:
//
//   attslam::testing::AllocationCounter::Reset();
//   attslam::testing::AllocationCounter::Arm(true);
//   ... code under test ...
//   attslam::testing::AllocationCounter::Arm(false);
//   EXPECT_EQ(attslam::testing::AllocationCounter::Count(), 0);
//
// Arm counts every thread's allocations. ArmThisThread counts only the calling thread's: what a test of one
// stage's hot path wants when other stages (or a library's worker pool) run beside it on their own schedule.
//
// The replacement returns std::malloc memory and frees with std::free, so memory allocated before or after arming
// is handled the same way. OpenCV's cv::Mat buffers come from cv::fastMalloc, not operator new: check their
// storage pointers separately.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace attslam::testing {

class AllocationCounter {
 public:
  static void Reset() { count().store(0, std::memory_order_relaxed); }
  static void Arm(bool on) { armed().store(on, std::memory_order_relaxed); }
  static long Count() { return count().load(std::memory_order_relaxed); }
  static void ArmThisThread(bool on) { thread_armed() = on; }
  static void Record() {
    if (armed().load(std::memory_order_relaxed) || thread_armed()) count().fetch_add(1, std::memory_order_relaxed);
  }

 private:
  // A constant-initialised thread_local bool needs no dynamic TLS initialisation, so operator new may read it on
  // any thread at any time.
  static bool& thread_armed() {
    static thread_local bool a = false;
    return a;
  }
  // Function-local statics: usable from operator new during static initialisation.
  static std::atomic<bool>& armed() {
    static std::atomic<bool> a{false};
    return a;
  }
  static std::atomic<long>& count() {
    static std::atomic<long> c{0};
    return c;
  }
};

}  // namespace attslam::testing

// Every replaceable form that allocates (plain, array, and their nothrow forms, which libstdc++'s std::stable_sort
// buffer uses) and every form that frees: a form left out would pair the sanitizer's allocator with std::free.
// Over-aligned forms are not replaced; nothing in attslam uses them.
namespace attslam::testing::internal {
inline void* CountedMalloc(std::size_t n) noexcept {
  AllocationCounter::Record();
  return std::malloc(n == 0 ? 1 : n);
}
}  // namespace attslam::testing::internal

void* operator new(std::size_t n) {
  if (void* p = attslam::testing::internal::CountedMalloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = attslam::testing::internal::CountedMalloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return attslam::testing::internal::CountedMalloc(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return attslam::testing::internal::CountedMalloc(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
