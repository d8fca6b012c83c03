// k-means clustering of feature vectors into a dictionary of visual words, and the bag-of-words
// histogram over such a dictionary (Kasaei, IROS 2019, section III-B: "the dictionary is
// constructed by clustering the features using the k-means algorithm").
//
// Initialisation is k-means++ (Arthur and Vassilvitskii, 2007: D^2 sampling, seeded), then
// Lloyd iterations (Lloyd, 1982). The assignment step runs on params.threads threads and its
// result does not depend on the thread count; the update step is sequential in row order, so
// the same seed gives the same dictionary bit for bit on any number of threads.
//
// Empty clusters are reseeded deterministically: each empty cluster (in index order) takes the
// point farthest from its current centre (ties: lowest row), which leaves its old cluster.
//
// Threading: free functions, safe to call from many threads at once (the optional memo below is
// the only shared state, under a mutex).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "oe3d/core/random.h"
#include "oe3d/core/types.h"

namespace oe3d::dictionary {

struct KMeansParams {
    int clusters = 90;         // k: the paper's V for the shared dictionary, V^c per category
    int max_iterations = 100;  // Lloyd iterations at most (0 = only k-means++ and one assignment)
    double tolerance = 1e-4;   // stop when the objective improves by less than this fraction
    std::uint64_t seed = 1;    // k-means++ seeding
    int threads = 1;           // assignment step; 0 = every core

    // Throws InvalidArgument naming the field when a value cannot work.
    void Validate() const;
};

struct KMeansResult {
    // Dim: (clusters, dimensions); row j is the centre (visual word) j.
    FeatureMatrix centres;
    // Dim: (rows of data); assignment[i] = index of the centre nearest row i.
    std::vector<int> assignment;
    // Sum over rows of the squared Euclidean distance to the assigned centre (in double).
    double objective = 0.0;
    // Lloyd iterations run (each = one update + one assignment).
    int iterations = 0;
};

// Clusters the rows of `data` (Dim: (n, d)) into params.clusters centres.
// Throws InvalidArgument for bad params, InvalidInput when data has fewer rows than clusters
// (callers ask min(k, n)) or a non-finite value.
KMeansResult KMeans(const FeatureMatrix& data, const KMeansParams& params);

// Memoisation of KMeans within the process, off unless asked for: KMeans is a pure function
// of the data, params.clusters, max_iterations, tolerance and seed (not of threads), so a call
// whose inputs equal a remembered call's returns that call's result, bit for bit the result it
// would compute. Inputs are recognised by two 64-bit hashes of the data's bytes and its shape
// plus those parameters (not cryptographic: an accidental collision of all of them is the one
// way to a wrong answer). Used by the sweeps, whose configurations share shared dictionaries
// (same features, folds, V, seed) and category dictionaries (same features, folds, V^c, seed):
// docs/evaluation.md. Thread-safe; least recently used results leave first.
struct KMeansMemoStats {
    std::size_t hits = 0, misses = 0;  // lookups since the start of the process
    std::size_t entries = 0, bytes = 0, capacity = 0;
};
// At most `bytes` of results are kept (0 = off: nothing kept, no hashing; the default).
void SetKMeansMemo(std::size_t bytes);
KMeansMemoStats GetKMeansMemoStats();
// The memo on with at least `bytes` while the object lives; the previous capacity after.
class KMeansMemoScope {
  public:
    explicit KMeansMemoScope(std::size_t bytes);
    ~KMeansMemoScope();
    KMeansMemoScope(const KMeansMemoScope&) = delete;
    KMeansMemoScope& operator=(const KMeansMemoScope&) = delete;

  private:
    std::size_t previous_;
};

// Lloyd iterations from the given initial centres (Dim: (k, d), k <= n); params.clusters and
// params.seed are ignored (k = rows of `initial`). Used to re-cluster a category-specific
// dictionary from its current words. Empty clusters are reseeded as in KMeans.
KMeansResult Lloyd(const FeatureMatrix& data, FeatureMatrix initial, const KMeansParams& params);

// k-means++ seeding: `count` rows of `data` chosen by D^2 sampling, the distances taken to the
// rows of `existing` (Dim: (m, d), may have 0 rows) and to the rows chosen so far. With no
// existing centres the first centre is a uniform row. Returns Dim: (count, d). Rows that
// coincide with a centre are never chosen while any other row is left.
// Throws InvalidInput when count > n.
FeatureMatrix KMeansPlusPlus(const FeatureMatrix& data, const FeatureMatrix& existing, int count,
                             Rng& rng);

// Index of the nearest word (Euclidean) for each row of `features`.
// Dim: words (k, d), features (n, d) -> (n). Uses ||x||^2 - 2 x.c + ||c||^2 with float dot
// products (the words packed once per call, 4 rows x 96 words per kernel pass), then re-checks
// every word within the products' rounding bound of the nearest exactly (double precision,
// direct differences), so the result equals a brute-force loop's (ties: lowest word index).
// k = 0 and n > 0 throws InvalidInput; d mismatch throws InvalidArgument.
std::vector<int> NearestCentres(FeatureMatrixRef words, const FeatureMatrix& features,
                                int threads = 1);

// Sum over rows of the squared distance to the nearest word (double). Dim as NearestCentres.
double KMeansObjective(FeatureMatrixRef words, const FeatureMatrix& features, int threads = 1);

// The bag-of-words representation: h[j] = fraction of the rows of `features` whose nearest word
// is j. Dim: (k), sums to 1; all zeros when features has no rows.
Vector WordHistogram(FeatureMatrixRef words, const FeatureMatrix& features);

// Word counts from indices (e.g. NearestCentres' result), normalised to sum to 1 (all zeros
// for no indices). Dim: (words).
Vector NormalisedHistogram(const std::vector<int>& indices, int words);

}  // namespace oe3d::dictionary
