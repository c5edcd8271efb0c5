#pragma once
// What the batch entry points (ik_batch.cpp, fk_batch.cpp) share: how a batch is cut into
// chunks for the OpenMP team and into blocks for a robot with frames, the names of items in
// messages, and the count of items the kernels did (detail::kernel_items).
#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "bezga/core/error.hpp"
#include "bezga/core/threads.hpp"

namespace bezga::simd {

using RowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

// A robot with frames goes to the kernels in blocks this small (a multiple of every lane count,
// and a divisor of kChunk), so that its mapped poses (8 KB), or the poses and frames to map
// after the FK kernel, are still in L1 when they are used.
constexpr std::size_t kMappedBlock = 64;

// Blocks of this many items go to one thread at a time: a multiple of every lane count, and
// fixed, so which items the scalar tail of a block takes does not depend on the thread count.
constexpr std::size_t kChunk = 8192;

// "what" for a single item, "what[i]" in a batch of several.
inline std::string item_name(const char* what, std::size_t i, std::size_t n) {
  return n == 1 ? std::string(what) : std::string(what) + "[" + std::to_string(i) + "]";
}

// Adds count to the items the general-pose IK and the FK kernels have done (kernel_items.cpp).
void count_kernel_items(std::size_t count);

// Runs body(begin, end) over [0, n) in chunks, on the OpenMP team when that pays; body returns
// an error message (empty = none). The first chunk's error, in index order, is thrown. The team
// has at most one thread per chunk and kMaxThreads in all, whatever OMP_NUM_THREADS says (libgomp
// ends the process when it cannot start a thread).
template <class Body>
void over_chunks(std::size_t n, const Body& body) {
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  if (chunks <= 1 || omp_in_parallel() || omp_get_max_threads() == 1) {
    const std::string error = body(std::size_t(0), n);
    if (!error.empty()) throw InvalidArgument(error);
    return;
  }
  std::vector<std::string> errors(chunks);
  const long long count = static_cast<long long>(chunks);
  const int team = static_cast<int>(std::min<std::size_t>(
      {static_cast<std::size_t>(omp_get_max_threads()), chunks, static_cast<std::size_t>(kMaxThreads)}));
#pragma omp parallel for schedule(static) num_threads(team)
  for (long long c = 0; c < count; ++c) {
    const std::size_t begin = static_cast<std::size_t>(c) * kChunk;
    errors[static_cast<std::size_t>(c)] = body(begin, std::min(n, begin + kChunk));
  }
  for (const std::string& e : errors)
    if (!e.empty()) throw InvalidArgument(e);
}

}  // namespace bezga::simd
