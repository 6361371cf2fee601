#pragma once
// Stable hashes for deployment identity and per-component seeds. Defined
// here (not std::hash) so that they are the same on every build and host.

#include <cstdint>
#include <string_view>

namespace sbw {

constexpr uint64_t fnv1a64(std::string_view text, uint64_t h = 0xcbf29ce484222325ULL) {
  for (char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

// SplitMix64 finaliser: spreads nearby seeds over the whole range.
constexpr uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace sbw
