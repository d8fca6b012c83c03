// k-means at the size of the paper's shared dictionary: V = 90 words over ~70k spin images of
// 153 bins (IW = 8), as one fold's pool of restaurant20 views gives (whole, then its k-means++
// seeding and its Lloyd iterations apart); and the nearest-word search that every
// representation runs per view.
//
// The data are synthetic spin-image-like rows (non-negative, summing to 1, mass concentrated
// near a random "radius" per row) so that the benchmark does not depend on the feature module.
#include <benchmark/benchmark.h>

#include "oe3d/core/random.h"
#include "oe3d/dictionary/kmeans.h"

namespace {

using oe3d::FeatureMatrix;
using oe3d::Rng;

FeatureMatrix SpinLike(Eigen::Index rows, std::uint64_t seed) {
    constexpr int kAlpha = 9, kBeta = 17;  // (IW + 1) x (2 IW + 1) bins
    Rng rng(seed);
    FeatureMatrix m = FeatureMatrix::Zero(rows, kAlpha * kBeta);
    for (Eigen::Index i = 0; i < rows; ++i) {
        const double radius = rng.Uniform() * kAlpha;
        const double height = rng.Uniform() * kBeta;
        for (int p = 0; p < 60; ++p) {
            const double a = radius + (rng.Uniform() - 0.5) * 4.0;
            const double b = height + (rng.Uniform() - 0.5) * 8.0;
            if (a < 0 || a >= kAlpha || b < 0 || b >= kBeta) continue;
            m(i, static_cast<int>(a) * kBeta + static_cast<int>(b)) += 1.0f;
        }
        const float sum = m.row(i).sum();
        if (sum > 0) m.row(i) /= sum;
    }
    return m;
}

const FeatureMatrix& Pool() {
    static const FeatureMatrix pool = SpinLike(70000, 1);
    return pool;
}

void BM_SharedDictionary(benchmark::State& state) {
    oe3d::dictionary::KMeansParams params;
    params.clusters = 90;
    params.threads = static_cast<int>(state.range(0));
    int iterations = 0;
    for (auto _ : state) {
        const auto result = oe3d::dictionary::KMeans(Pool(), params);
        iterations = result.iterations;
        benchmark::DoNotOptimize(result.objective);
    }
    state.counters["lloyd_iterations"] = iterations;
}
BENCHMARK(BM_SharedDictionary)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The two halves of BM_SharedDictionary/1: the k-means++ seeding of the 90 words, and Lloyd's
// iterations from that seeding (the same centres every repetition).
void BM_KMeansPlusPlus(benchmark::State& state) {
    const FeatureMatrix none(0, Pool().cols());
    for (auto _ : state) {
        Rng rng(1);
        benchmark::DoNotOptimize(oe3d::dictionary::KMeansPlusPlus(Pool(), none, 90, rng).data());
    }
}
BENCHMARK(BM_KMeansPlusPlus)->Unit(benchmark::kMillisecond);

void BM_Lloyd(benchmark::State& state) {
    Rng rng(1);
    const FeatureMatrix initial =
        oe3d::dictionary::KMeansPlusPlus(Pool(), FeatureMatrix(0, Pool().cols()), 90, rng);
    oe3d::dictionary::KMeansParams params;
    int iterations = 0;
    for (auto _ : state) {
        const auto result = oe3d::dictionary::Lloyd(Pool(), initial, params);
        iterations = result.iterations;
        benchmark::DoNotOptimize(result.objective);
    }
    state.counters["lloyd_iterations"] = iterations;
    // Rows visited: one pass over the pool per iteration.
    state.SetItemsProcessed(state.iterations() * iterations * Pool().rows());
}
BENCHMARK(BM_Lloyd)->Unit(benchmark::kMillisecond);

void BM_NearestCentres(benchmark::State& state) {
    Rng rng(2);
    const FeatureMatrix words = SpinLike(static_cast<Eigen::Index>(state.range(0)), 3);
    const FeatureMatrix view = SpinLike(77, 4);  // one restaurant20 view at voxel 0.02 m
    for (auto _ : state) benchmark::DoNotOptimize(oe3d::dictionary::NearestCentres(words, view));
    state.SetItemsProcessed(state.iterations() * view.rows());
}
BENCHMARK(BM_NearestCentres)->Arg(70)->Arg(90)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
