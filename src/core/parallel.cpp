#include "oe3d/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace oe3d {

int ResolveThreads(int requested) {
    if (requested > 0) return requested;
    const unsigned hardware = std::thread::hardware_concurrency();
    return hardware == 0 ? 1 : static_cast<int>(hardware);
}

namespace {

// Runs worker(t) on `threads` threads (the caller's being one) and rethrows the first error.
void RunWorkers(int threads, const std::function<void(int)>& worker) {
    std::exception_ptr error;
    std::mutex error_mutex;
    auto guarded = [&](int t) {
        try {
            worker(t);
        } catch (...) {
            std::lock_guard lock(error_mutex);
            if (!error) error = std::current_exception();
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads - 1));
    for (int t = 1; t < threads; ++t) pool.emplace_back(guarded, t);
    guarded(0);
    for (auto& thread : pool) thread.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace

void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& body) {
    if (n == 0) return;
    const auto workers = static_cast<int>(
        std::min<std::size_t>(n, static_cast<std::size_t>(ResolveThreads(threads))));
    if (workers == 1) {
        for (std::size_t i = 0; i < n; ++i) body(i);
        return;
    }
    RunWorkers(workers, [&](int t) {
        const std::size_t begin =
            n * static_cast<std::size_t>(t) / static_cast<std::size_t>(workers);
        const std::size_t end =
            n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(workers);
        for (std::size_t i = begin; i < end; ++i) body(i);
    });
}

void ParallelForDynamic(std::size_t n, int threads, const std::function<void(std::size_t)>& body) {
    if (n == 0) return;
    const auto workers = static_cast<int>(
        std::min<std::size_t>(n, static_cast<std::size_t>(ResolveThreads(threads))));
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    RunWorkers(workers, [&](int) {
        for (std::size_t i = next++; i < n && !failed; i = next++) {
            try {
                body(i);
            } catch (...) {
                failed = true;
                throw;
            }
        }
    });
}

}  // namespace oe3d
