#pragma once
// Forcing a SIMD variant in tests: simd/variant.cpp reads BEZGA_SIMD on every call.
#include <cstdlib>
#include <string>
#include <vector>

#include "bezga/kinematics/ik.hpp"

namespace bezga::testing_support {

// Sets BEZGA_SIMD (or clears it, given nullptr) for its lifetime and restores what was there.
class ForcedVariant {
 public:
  explicit ForcedVariant(const char* name) {
    if (const char* old = std::getenv("BEZGA_SIMD")) had_ = true, old_ = old;
    if (name)
      setenv("BEZGA_SIMD", name, 1);
    else
      unsetenv("BEZGA_SIMD");
  }
  explicit ForcedVariant(const std::string& name) : ForcedVariant(name.c_str()) {}
  ~ForcedVariant() {
    if (had_)
      setenv("BEZGA_SIMD", old_.c_str(), 1);
    else
      unsetenv("BEZGA_SIMD");
  }
  ForcedVariant(const ForcedVariant&) = delete;
  ForcedVariant& operator=(const ForcedVariant&) = delete;

 private:
  bool had_ = false;
  std::string old_;
};

// The variants that can actually run here: forcing one that is not compiled in or not
// supported by the CPU falls back to a lower one.
inline std::vector<std::string> runnable_variants() {
  std::vector<std::string> out;
  for (const char* v : {"scalar", "sse2", "avx2", "avx512"}) {
    ForcedVariant forced(v);
    if (simd_variant() == std::string(v)) out.push_back(v);
  }
  return out;
}

}  // namespace bezga::testing_support
