#include "aspect/util/hash.h"

namespace aspect {

uint64_t fnv1a(uint64_t hash, const void* data, size_t size) {
  constexpr uint64_t kFnvPrime = 0x100000001b3ull;
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= kFnvPrime;
  }
  return hash;
}

}  // namespace aspect
