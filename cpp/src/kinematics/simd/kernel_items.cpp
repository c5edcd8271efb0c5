// The test hooks of kernel_items.hpp: the kernels' item count and their atan2.
#include "bezga/kinematics/kernel_items.hpp"

#include <atomic>
#include <cmath>

#include "batch_common.hpp"
#include "kernel_table.hpp"

namespace bezga {
namespace {

std::atomic<std::uint64_t> kernel_item_count{0};

}  // namespace

void simd::count_kernel_items(std::size_t count) {
  if (count) kernel_item_count.fetch_add(count, std::memory_order_relaxed);
}

namespace detail {

std::uint64_t kernel_items() { return kernel_item_count.load(std::memory_order_relaxed); }

void simd_atan2(const double* y, const double* x, std::size_t n, double* out) {
  for (std::size_t i = simd::run(simd::chosen_variant(), &simd::KernelTable::atan2, y, x, n, out); i < n; ++i)
    out[i] = std::atan2(y[i], x[i]);
}

}  // namespace detail
}  // namespace bezga
