#pragma once
// The core's one definition of pi. Free of Eigen and of functions, so that the SIMD kernels,
// compiled with their own instruction-set flags, can include it too.
namespace bezga {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

}  // namespace bezga
