// Data parallelism over an index range with plain std::threads (no global pool, no state).
#pragma once

#include <cstddef>
#include <functional>

namespace oe3d {

// A thread count means the same wherever one is given: n > 0 threads, kEveryCore every hardware
// thread. Where a count overrides a parameter's `threads` (Method::SetThreads,
// Agent::SetThreads, Memory::SetThreads), kParamsThreads keeps the parameter's own; each says
// which of the two it starts with.
inline constexpr int kEveryCore = 0;
inline constexpr int kParamsThreads = -1;

// Number of worker threads to use for `requested` (0 = every hardware thread, at least 1).
int ResolveThreads(int requested);

// Calls body(i) for every i in [0, n), split into contiguous chunks over `threads` threads
// (0 = all cores). The first exception thrown by any body is rethrown in the caller after
// every thread has stopped. Results are deterministic as long as body(i) depends only on i.
void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& body);

// Like ParallelFor, but hands out indices one at a time (dynamic schedule), for items of very
// different cost such as cross-validation folds or sweep configurations.
void ParallelForDynamic(std::size_t n, int threads, const std::function<void(std::size_t)>& body);

}  // namespace oe3d
