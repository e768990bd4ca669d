// 64-bit FNV-1a of bytes: the state's hash (StateHash, determinism tests),
// the checksum of a session's file and the fingerprint of a request. Not
// cryptographic: it catches change and damage, not an adversary.
#pragma once

#include <cstdint>
#include <string_view>

namespace hairsim {

inline uint64_t Fnv1a64(std::string_view bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

}  // namespace hairsim
