// A bounded FIFO of encoded messages: the in-process bench passes every sample and command
// through it as LCM-encoded bytes, i.e. the LCM path without the transport.
#pragma once

#include <array>
#include <cstddef>
#include <cstring>

namespace damperctl::sim {

template <std::size_t Slots, std::size_t SlotBytes>
class MessageRing {
 public:
  // Space for the next message, or nullptr when full.
  unsigned char* reserve() { return size_ == Slots ? nullptr : slots_[(head_ + size_) % Slots].data(); }
  void commit(int length) {
    lengths_[(head_ + size_) % Slots] = length;
    ++size_;
  }
  // Oldest message, or nullptr when empty; release() drops it.
  const unsigned char* front(int& length) const {
    if (size_ == 0) return nullptr;
    length = lengths_[head_];
    return slots_[head_].data();
  }
  void release() {
    head_ = (head_ + 1) % Slots;
    --size_;
  }
  static constexpr int slot_bytes() { return static_cast<int>(SlotBytes); }

 private:
  std::array<std::array<unsigned char, SlotBytes>, Slots> slots_{};
  std::array<int, Slots> lengths_{};
  std::size_t head_ = 0, size_ = 0;
};

}  // namespace damperctl::sim
