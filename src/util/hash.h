#pragma once
// FNV-1a (64 bit): a stable hash of a text for cache and resume keys (not for security).

#include <cstdint>
#include <cstdio>
#include <string>

namespace lvba {

inline uint64_t Fnv1a64(const std::string& text) {
  uint64_t hash = 1469598103934665603ULL;
  for (unsigned char c : text) hash = (hash ^ c) * 1099511628211ULL;
  return hash;
}

// 16 hex digits.
inline std::string Fnv1a64Hex(const std::string& text) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(Fnv1a64(text)));
  return hex;
}

}  // namespace lvba
