// Portable, reproducible random numbers (SPEC section 4 and 11).
//
// std::mt19937_64 is specified bit for bit by the C++ standard; the std:: distributions are not.
// So seeds come from a stable hash, uniforms from the top 53 bits of the engine's output and
// normals from the project's own Box-Muller transform: the same seed gives the same numbers with
// any standard library.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace ridesense::math {

/// 64-bit FNV-1a hash of the bytes of `text` (stable across platforms and runs).
std::uint64_t stable_hash(std::string_view text);

/// Seed of one stream: a stable mix (splitmix64) of the master seed and the hash of a name
/// (scenario id, or scenario id + signal name).
std::uint64_t derive_seed(std::uint64_t master_seed, std::string_view name);

/// Standard-normal generator on std::mt19937_64 with a portable transform.
class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in the open interval (0, 1), from the engine's top 53 bits.
  double uniform();
  /// N(0, 1) by the Box-Muller transform (pairs; the second value is cached).
  double normal();

 private:
  std::mt19937_64 engine_;
  bool has_cached_ = false;
  double cached_ = 0.0;
};

}  // namespace ridesense::math
