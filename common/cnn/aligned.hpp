// Cache-line aligned storage for the CNN's tensors. Every buffer starts on a
// 64-byte boundary and every per-sample slice is a multiple of 16 scalars long,
// so that each sample, in every batch and every network instance, has the same
// alignment: Eigen's vectorised kernels then take the same path, and a window's
// result does not depend on where in a batch, or in which instance, it is computed.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace rotorguard::cnn {

inline constexpr std::size_t kTensorAlignBytes = 64;
inline constexpr int kSampleStridePad = 16;  // scalars

// The per-sample stride of a tensor of `size` scalars.
constexpr int padded_stride(int size) noexcept {
  return (size + kSampleStridePad - 1) / kSampleStridePad * kSampleStridePad;
}

template <typename T>
struct CacheAlignedAllocator {
  using value_type = T;
  CacheAlignedAllocator() noexcept = default;
  template <typename U>
  CacheAlignedAllocator(const CacheAlignedAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{kTensorAlignBytes}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{kTensorAlignBytes}); }
  template <typename U>
  bool operator==(const CacheAlignedAllocator<U>&) const noexcept { return true; }
  template <typename U>
  bool operator!=(const CacheAlignedAllocator<U>&) const noexcept { return false; }
};

template <typename T>
using AlignedVector = std::vector<T, CacheAlignedAllocator<T>>;

}  // namespace rotorguard::cnn
