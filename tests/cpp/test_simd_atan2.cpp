// The SIMD kernels' atan2 (cpp/src/kinematics/simd/atan2.hpp) on every variant this build and CPU run,
// against std::atan2: within 3 ulps (as xsimd's own atan2) on random arguments over many magnitudes, and exactly std's
// quadrants and signs on the axes and signed zeros.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/kernel_items.hpp"
#include "forced_variant.hpp"

namespace bezga {
namespace {

using testing_support::ForcedVariant;
using testing_support::runnable_variants;

// Distance in units in the last place (both finite, same sign or both zero-ish).
double ulps(double a, double b) {
  if (a == b) return 0;
  const double spacing = std::nextafter(std::abs(b), std::numeric_limits<double>::infinity()) - std::abs(b);
  return std::abs(a - b) / spacing;
}

TEST(SimdAtan2, EveryVariantIsWithinThreeUlpsOfStdAtan2) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), exponent(-30.0, 30.0);
  const std::size_t n = 200003;
  std::vector<double> y(n), x(n);
  for (std::size_t i = 0; i < n; ++i) {
    // Half on the unit square (the kernels' use), half over magnitudes 1e-9 .. 1e9 apart.
    const double scale = i % 2 ? std::exp(exponent(rng)) : 1.0;
    y[i] = unit(rng) * scale, x[i] = unit(rng);
  }
  for (const std::string& v : runnable_variants()) {
    ForcedVariant forced(v);
    std::vector<double> out(n);
    detail::simd_atan2(y.data(), x.data(), n, out.data());
    double worst = 0;
    std::size_t at = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double u = ulps(out[i], std::atan2(y[i], x[i]));
      if (u > worst) worst = u, at = i;
    }
    EXPECT_LE(worst, 3.0) << v << ": atan2(" << y[at] << ", " << x[at] << ") = " << out[at] << ", std "
                          << std::atan2(y[at], x[at]);
  }
}

TEST(SimdAtan2, AxesAndSignedZerosGiveStdsQuadrants) {
  const double big = 1e300, tiny = 1e-300, pi = bezga::kPi;
  // y, x pairs (zero with zero is NaN, as xsimd's: the kernels select their own value there).
  const std::vector<double> y = {0.0,  -0.0,  0.0, -0.0, 1.0, -1.0, 1.0, -1.0,
                                 tiny, -tiny, big, 1.0,  1.0, -1.0, 2.0, -3.0};
  const std::vector<double> x = {
      1.0, 1.0, -1.0, -1.0, 0.0, 0.0, -0.0, -0.0, -big, -big, tiny, 1.0, -1.0, -1.0, 2.0 * std::tan(pi / 8), 3.0};
  for (const std::string& v : runnable_variants()) {
    ForcedVariant forced(v);
    std::vector<double> out(y.size());
    detail::simd_atan2(y.data(), x.data(), y.size(), out.data());
    for (std::size_t i = 0; i < y.size(); ++i) {
      const double expected = std::atan2(y[i], x[i]);
      EXPECT_LE(ulps(out[i], expected), 3.0) << v << ": atan2(" << y[i] << ", " << x[i] << ")";
      EXPECT_EQ(std::signbit(out[i]), std::signbit(expected)) << v << ": atan2(" << y[i] << ", " << x[i] << ")";
    }
    // Eight (0, 0) pairs, a whole block on every variant (the tail would be std's).
    const double zero_y[8] = {0.0, -0.0, 0.0, -0.0, 0.0, -0.0, 0.0, -0.0},
                 zero_x[8] = {0.0, 0.0, -0.0, -0.0, 0.0, 0.0, -0.0, -0.0};
    double nan_out[8];
    detail::simd_atan2(zero_y, zero_x, 8, nan_out);
    for (int i = 0; i < 8 && v != "scalar"; ++i) EXPECT_TRUE(std::isnan(nan_out[i])) << v << " " << i;
  }
}

}  // namespace
}  // namespace bezga
