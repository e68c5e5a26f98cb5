// 64-bit FNV-1a hash (Fowler, Noll, Vo): the task hash of the parameters and
// the checksum of the checkpoint files.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rodflow::jobrunner {

inline constexpr std::uint64_t kFnvOffset = 1469598103934665603ULL;

// Continues hash h over `bytes` bytes at data.
inline std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t bytes) noexcept {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < bytes; ++k) {
    h ^= p[k];
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace rodflow::jobrunner
