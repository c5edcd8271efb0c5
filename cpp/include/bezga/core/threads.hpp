#pragma once
// The most threads any part of the core starts, whether asked for (ga.threads, --workers) or
// taken from OpenMP's default (OMP_NUM_THREADS): the GA's pool and the batch kernels' teams.

namespace bezga {

constexpr int kMaxThreads = 1024;

}  // namespace bezga
