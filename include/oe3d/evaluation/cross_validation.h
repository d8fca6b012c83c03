// Seeded stratified k-fold cross-validation of one agent configuration (Kasaei 2019, section
// V-B, Table II). Per fold: the shared dictionary's pool is a seeded 75% of the training views
// (the paper; at most pool_max_rows spin images), every training view is taught (one Teach per
// category, categories in index order), the shared topics are re-learned once (UpdateTopics),
// and every held-out view is recognised. Folds run in parallel (each fold its own agent, on one
// thread unless parallel_folds leaves it more), so results do not depend on the thread count.
// Definitions: docs/evaluation.md
// ("Cross-validation").
//
// Memory: a fold's agent holds the features of every training view (the methods keep their
// instances'); from a FeatureSource the fold reads one category's training views at a time to
// teach them, then one test view at a time, so nothing else holds a view.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "oe3d/evaluation/feature_source.h"
#include "oe3d/evaluation/labelled_set.h"
#include "oe3d/evaluation/metrics.h"
#include "oe3d/evaluation/progress.h"
#include "oe3d/evaluation/splits.h"
#include "oe3d/features/features.h"
#include "oe3d/learning/agent.h"

namespace oe3d::evaluation {

// Rng stream (Rng(seed).Fork) of fold f's pool: kPoolStream + f.
inline constexpr std::uint64_t kPoolStream = 1000;

struct CrossValParams {
    int folds = 10;
    std::uint64_t seed = 1;  // folds and pools
    SplitKind split = SplitKind::kView;
    double pool_fraction = 0.75;
    std::int64_t pool_max_rows = kDefaultPoolMaxRows;  // the pool's cap (SamplePool)
    int threads = 0;                                   // folds in parallel; 0 = every core
    // Folds run at once (0 = threads). Each holds an agent of every training view, so fewer at
    // once hold less; the threads left over recognise within a fold (Agent::SetThreads: no result
    // depends on it).
    int parallel_folds = 0;
    // Called once per finished fold (unit "fold", score = the fold's accuracy); see progress.h.
    ProgressCallback progress;

    void Validate() const;
};

struct FoldResult {
    int fold = 0;
    double accuracy = 0.0;
    std::size_t train_views = 0, test_views = 0, pool_views = 0;
    std::size_t pool_rows = 0;  // spin images in the pool
    std::uint64_t pool_seed = 0;
    double seconds = 0.0;  // teach + recognise, this fold
    ConfusionMatrix confusion;
};

struct CrossValResult {
    learning::AgentParams params;
    CrossValParams cv;
    std::vector<std::string> categories;
    std::vector<FoldResult> folds;
    std::vector<int> fold_of_view;  // per view: the fold that held it out
    ConfusionMatrix confusion;      // summed over folds
    MeanStd accuracy;               // over folds
    double seconds = 0.0;           // wall time of the whole run (features excluded)
};

// `features.Get(v)` are the features of view v of `set`.
CrossValResult CrossValidate(const LabelledSet& set, const FeatureSource& features,
                             const learning::AgentParams& params, const CrossValParams& cv);
// The same over features held in memory: `features[v]` are view v's.
CrossValResult CrossValidate(const LabelledSet& set,
                             std::span<const features::ViewFeatures> features,
                             const learning::AgentParams& params, const CrossValParams& cv);

}  // namespace oe3d::evaluation
