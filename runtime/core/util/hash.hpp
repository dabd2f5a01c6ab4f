// A content hash for what a material records of the user stage files it uses (docs/MATERIAL_FORMAT.md, "stages"):
// not a cryptographic hash, a fingerprint that tells a changed file from the one the material was saved with.
#pragma once
#include <cstdint>
#include <string>

namespace relief {

// "fnv1a64:" and the 64-bit FNV-1a hash of the bytes, in 16 hex digits.
inline std::string content_hash(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  static const char* hex = "0123456789abcdef";
  std::string out = "fnv1a64:";
  for (int i = 15; i >= 0; --i) out += hex[(h >> (4 * i)) & 0xf];
  return out;
}

}  // namespace relief
