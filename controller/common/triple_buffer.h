// Lock-free single-producer / single-consumer handover of the latest value (triple
// buffer): the writer fills back(), Publish() swaps it with the shared middle slot;
// the reader's Acquire() swaps the middle slot with its front slot when a new value was
// published. Neither side ever waits or allocates (slots are swapped by index, the
// values are never copied), so the 400 Hz loop can take the planner's newest plan
// without blocking, and the planner never blocks on the loop.
#pragma once

#include <array>
#include <atomic>

namespace stride::common {

template <typename T>
class TripleBuffer {
 public:
  // writer side
  T& back() { return slots_[back_]; }
  void Publish() { back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex; }
  // reader side: true when front() changed
  bool Acquire() {
    if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }
  const T& front() const { return slots_[front_]; }
  T& front_mutable() { return slots_[front_]; }

 private:
  static constexpr int kIndex = 3, kFresh = 4;
  std::array<T, 3> slots_{};
  int back_ = 0;
  std::atomic<int> middle_{1};
  int front_ = 2;
};

}  // namespace stride::common
