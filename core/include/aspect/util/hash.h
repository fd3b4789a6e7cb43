#pragma once
// FNV-1a, 64 bits: the checksum inside Aspect's binary files and the hash in its sidecars' names.
// Not cryptographic: it detects damage and tells contents apart, it does not resist forgery.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace aspect {

inline constexpr uint64_t kFnvOffsetBasis = 0xcbf29ce484222325ull;

// Continues `hash` over `size` bytes (start from kFnvOffsetBasis).
uint64_t fnv1a(uint64_t hash, const void* data, size_t size);

inline uint64_t fnv1a(std::string_view bytes) {
  return fnv1a(kFnvOffsetBasis, bytes.data(), bytes.size());
}

}  // namespace aspect
