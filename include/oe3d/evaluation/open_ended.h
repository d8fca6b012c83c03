// The open-ended protocol run with real agents: several simulated-teacher runs (see
// simulated_teacher.h), each with its own agent, in parallel (Kasaei 2019, section V-C,
// Table III).
//
// The shared dictionary's pool: the authors build the dictionary offline, once, before the
// experiment; here it is a seeded sample of pool_fraction of the whole set
// (Rng(seed).Fork(kOpenEndedPoolStream)), at most pool_max_rows spin images (SamplePool), the
// same for every run of one seed.
//
// Memory: each run's agent holds the views it was taught and corrected with (the methods keep
// their instances' features); from a FeatureSource a run reads the view it teaches or asks
// about when it does, so the set's other views are never in memory.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "oe3d/evaluation/feature_source.h"
#include "oe3d/evaluation/labelled_set.h"
#include "oe3d/evaluation/progress.h"
#include "oe3d/evaluation/simulated_teacher.h"
#include "oe3d/evaluation/splits.h"
#include "oe3d/features/features.h"
#include "oe3d/learning/agent.h"

namespace oe3d::evaluation {

inline constexpr std::uint64_t kOpenEndedPoolStream = 2000;

struct OpenEndedParams {
    int runs = 10;
    // The runs made are first_run .. first_run + runs - 1: run r is the same whichever shard
    // of a larger set of runs makes it (its order is Rng(teacher.seed).Fork(r)), so that runs
    // can be split between jobs (experiments/slurm/open_ended.sbatch) and pooled afterwards.
    int first_run = 0;
    TeacherParams teacher;  // teacher.seed seeds the runs' shuffles and the pool
    double pool_fraction = 0.75;
    std::int64_t pool_max_rows = kDefaultPoolMaxRows;  // the pool's cap (SamplePool)
    int threads = 0;                                   // runs in parallel; 0 = every core
    // Called once per finished run (unit "run", score = the run's global classification
    // accuracy); see progress.h.
    ProgressCallback progress;

    void Validate() const;
};

struct OpenEndedResult {
    learning::AgentParams params;
    OpenEndedParams protocol;
    std::vector<std::string> categories;
    std::size_t pool_views = 0;
    std::size_t pool_rows = 0;  // spin images in the pool
    std::vector<TeacherRun> runs;
    std::vector<double> run_seconds;
    TeacherSummary summary;
    double seconds = 0.0;
};

// The teacher's learner backed by a learning::Agent over precomputed features (`features`
// must outlive it).
class AgentLearner : public Learner {
  public:
    AgentLearner(learning::Agent agent, const LabelledSet& set, const FeatureSource& features);
    void Teach(int category, std::span<const std::size_t> views) override;
    int Ask(std::size_t view) override;
    void Correct(std::size_t view, int true_category) override;
    const learning::Agent& agent() const { return agent_; }

  private:
    learning::Agent agent_;
    const LabelledSet& set_;
    const FeatureSource& features_;
};

// `features.Get(v)` are the features of view v of `set`.
OpenEndedResult RunOpenEnded(const LabelledSet& set, const FeatureSource& features,
                             const learning::AgentParams& params, const OpenEndedParams& protocol);
// The same over features held in memory: `features[v]` are view v's.
OpenEndedResult RunOpenEnded(const LabelledSet& set,
                             std::span<const features::ViewFeatures> features,
                             const learning::AgentParams& params, const OpenEndedParams& protocol);

}  // namespace oe3d::evaluation
