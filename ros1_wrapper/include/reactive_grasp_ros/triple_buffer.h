// A single-producer / single-consumer triple buffer: the lock-free hand-over between the
// planner thread (60 Hz) and the 1 kHz stream, in either direction.
//
// The writer fills `write_buffer()` and calls `publish()`; the reader calls `update()` and, if it
// returned true, reads the newest value in `read_buffer()`. Neither side ever waits: the writer
// always has a buffer of its own, the reader always sees a complete value (the latest published
// one; values published in between are skipped). One std::atomic exchange per operation, no
// mutex, no allocation. T must be trivially copyable (it is copied by value into the slots).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace reactive_grasp_ros {

template <class T>
class TripleBuffer {
  static_assert(std::is_trivially_copyable<T>::value, "TripleBuffer<T> needs a trivially copyable T");

 public:
  TripleBuffer() = default;
  explicit TripleBuffer(const T& initial) { slots_.fill(initial); }
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  // Writer side (one thread).
  T& write_buffer() noexcept { return slots_[back_]; }
  /// Makes the write buffer the newest value; the writer gets a fresh buffer.
  void publish() noexcept {
    const std::uint8_t old = middle_.exchange(static_cast<std::uint8_t>(back_ | kDirty), std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(old & kIndex);
  }
  /// Copies `value` into the write buffer and publishes it.
  void write(const T& value) noexcept {
    write_buffer() = value;
    publish();
  }

  // Reader side (one thread).
  /// True if a value newer than the current read buffer was published (it becomes the read buffer).
  bool update() noexcept {
    if ((middle_.load(std::memory_order_acquire) & kDirty) == 0) return false;
    const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = static_cast<std::uint8_t>(old & kIndex);
    return true;
  }
  const T& read_buffer() const noexcept { return slots_[front_]; }

  static constexpr bool is_always_lock_free = std::atomic<std::uint8_t>::is_always_lock_free;

 private:
  static constexpr std::uint8_t kIndex = 0x3;
  static constexpr std::uint8_t kDirty = 0x4;

  std::array<T, 3> slots_{};
  alignas(64) std::uint8_t back_ = 0;                // writer-owned
  alignas(64) std::atomic<std::uint8_t> middle_{1};  // shared: index | dirty bit
  alignas(64) std::uint8_t front_ = 2;               // reader-owned
};

static_assert(TripleBuffer<int>::is_always_lock_free, "std::atomic<uint8_t> must be lock-free");

}  // namespace reactive_grasp_ros
