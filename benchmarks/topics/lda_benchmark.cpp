// Gibbs sampling speed at the paper's sizes (V = 90 words, K = 70 topics), one thread.
//
//   BM_Sweep            one full sweep over 5,000 documents / 805k tokens; 50 sweeps timed
//   BM_AddDocument      incremental add of one 77-token document (G = 50 sweeps over it plus
//                       R = 2,000 rejuvenation tokens) into a model of 1,000 documents; also
//                       with G = 50, R = 0 and G = 0, R = 2,000 (the two parts apart)
//
// The corpus is drawn from an LDA model (topics ~ Dirichlet(0.1) over the words, proportions
// ~ Dirichlet(1)), so the counts are as skewed as a learned model's.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "oe3d/core/random.h"
#include "oe3d/topics/lda.h"

namespace {

using oe3d::Rng;
using oe3d::topics::Lda;
using oe3d::topics::LdaParams;

constexpr int kWords = 90;
constexpr int kTopics = 70;

// Dirichlet(a) from normalised Gamma(a) draws: Exp(1) for a = 1; for a < 1 Stuart's theorem,
// Gamma(a) = Gamma(a + 1) U^(1/a), with Gamma(a + 1) approximated by Exp(1) (close for small
// a; a benchmark corpus only needs realistic skew).
std::vector<double> Dirichlet(int n, double a, Rng& rng) {
    std::vector<double> x(static_cast<std::size_t>(n));
    double sum = 0.0;
    for (auto& v : x) {
        const double e = -std::log(1.0 - rng.Uniform());
        v = a >= 1.0 ? e : e * std::pow(rng.Uniform(), 1.0 / a);
        sum += v;
    }
    for (auto& v : x) v /= sum;
    return x;
}

int Draw(const std::vector<double>& p, Rng& rng) {
    double u = rng.Uniform();
    for (std::size_t i = 0; i < p.size(); ++i) {
        u -= p[i];
        if (u < 0) return static_cast<int>(i);
    }
    return static_cast<int>(p.size()) - 1;
}

std::vector<std::vector<int>> Corpus(int documents, int length, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<std::vector<double>> topics;
    for (int k = 0; k < kTopics; ++k) topics.push_back(Dirichlet(kWords, 0.1, rng));
    std::vector<std::vector<int>> corpus;
    for (int d = 0; d < documents; ++d) {
        const auto theta = Dirichlet(kTopics, 1.0, rng);
        std::vector<int> doc;
        for (int i = 0; i < length; ++i) doc.push_back(Draw(topics[Draw(theta, rng)], rng));
        corpus.push_back(std::move(doc));
    }
    return corpus;
}

LdaParams Params(int gibbs, int rejuvenation) {
    LdaParams params;
    params.words = kWords;
    params.topics = kTopics;
    params.gibbs_iterations = gibbs;
    params.rejuvenation_tokens = rejuvenation;
    params.seed = 1;
    return params;
}

void BM_Sweep(benchmark::State& state) {
    Lda lda(Params(0, 0));
    lda.AddDocuments(Corpus(5000, 161, 1));  // 805,000 tokens
    lda.Sweep(5);                            // past the initial state
    for (auto _ : state) lda.Sweep(1);
    state.SetItemsProcessed(state.iterations() * lda.NumTokens());
    state.counters["tokens"] = static_cast<double>(lda.NumTokens());
}
BENCHMARK(BM_Sweep)->Iterations(50)->Unit(benchmark::kMillisecond);

// Args: G (sweeps over the new document), R (rejuvenation tokens); items = token samples.
void BM_AddDocument(benchmark::State& state) {
    const auto gibbs = static_cast<int>(state.range(0));
    const auto rejuvenation = static_cast<int>(state.range(1));
    Lda lda(Params(gibbs, rejuvenation));
    const auto corpus = Corpus(1000 + 1000, 77, 2);
    for (int d = 0; d < 1000; ++d) lda.AddDocument(corpus[d]);
    std::size_t next = 1000;
    for (auto _ : state) {
        lda.AddDocument(corpus[next]);
        next = next + 1 < corpus.size() ? next + 1 : 1000;
    }
    // Token samples per add: 77 initial + G x 77 sweeps + R rejuvenation.
    state.SetItemsProcessed(state.iterations() * (77 + gibbs * 77 + rejuvenation));
}
// The paper's G = 50, R = 2,000; then the sweeps alone and the rejuvenation alone.
BENCHMARK(BM_AddDocument)
    ->Args({50, 2000})
    ->Args({50, 0})
    ->Args({0, 2000})
    ->ArgNames({"G", "R"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
