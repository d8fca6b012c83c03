#include "oe3d/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace oe3d {
namespace {

TEST(Parallel, VisitsEveryIndexOnce) {
    for (int threads : {1, 2, 3}) {
        std::vector<std::atomic<int>> hits(1000);
        ParallelFor(hits.size(), threads, [&](std::size_t i) { ++hits[i]; });
        for (auto& h : hits) EXPECT_EQ(h.load(), 1);
        std::vector<std::atomic<int>> dynamic_hits(1000);
        ParallelForDynamic(dynamic_hits.size(), threads, [&](std::size_t i) { ++dynamic_hits[i]; });
        for (auto& h : dynamic_hits) EXPECT_EQ(h.load(), 1);
    }
}

TEST(Parallel, RethrowsTheBodysError) {
    EXPECT_THROW(ParallelFor(100, 2,
                             [](std::size_t i) {
                                 if (i == 77) throw std::runtime_error("boom");
                             }),
                 std::runtime_error);
    EXPECT_THROW(ParallelForDynamic(100, 2,
                                    [](std::size_t i) {
                                        if (i == 3) throw std::runtime_error("boom");
                                    }),
                 std::runtime_error);
}

TEST(Parallel, ResolveThreads) {
    EXPECT_EQ(ResolveThreads(3), 3);
    EXPECT_GE(ResolveThreads(0), 1);
}

}  // namespace
}  // namespace oe3d
