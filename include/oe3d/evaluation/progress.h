// Progress of a long evaluation (cross-validation folds, open-ended runs, sweep
// configurations), reported through a callback so that a caller can log one line per finished
// unit wherever its output goes (a terminal, a log file, a scheduler's capture).
//
// Threading: the evaluations call the callback from their worker threads, one call at a time
// (under a lock), in the order the units finish; it must not throw (an exception is caught
// and ignored, it never stops the evaluation).
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string_view>

namespace oe3d::evaluation {

struct ProgressStep {
    std::string_view unit;           // "fold", "run" or "configuration"
    std::size_t index = 0;           // which one just finished (0-based fold, run, grid index)
    std::size_t done = 0;            // finished so far, this one included (1..total)
    std::size_t total = 0;           // to finish in this evaluation
    double elapsed_seconds = 0.0;    // since the evaluation started
    double remaining_seconds = 0.0;  // estimate: elapsed / done * (total - done)
    double score = -1.0;             // the unit's accuracy (fold) or -1 when it has none
    std::string_view error;          // empty, or why the unit failed (a sweep configuration)
};

// Empty = no reporting.
using ProgressCallback = std::function<void(const ProgressStep&)>;

// Counts the units of one evaluation as they finish and calls the callback, one call at a
// time; the clock starts at construction. Safe to call Finished from many threads.
class ProgressCounter {
  public:
    ProgressCounter(ProgressCallback callback, std::string_view unit, std::size_t total);
    void Finished(std::size_t index, double score = -1.0);
    // The unit ended with an error (counted as done; the step's score is -1).
    void Failed(std::size_t index, std::string_view error);

  private:
    void Report(std::size_t index, double score, std::string_view error);

    ProgressCallback callback_;
    std::string_view unit_;
    std::size_t total_;
    std::size_t done_ = 0;
    std::chrono::steady_clock::time_point start_;
    std::mutex mutex_;
};

}  // namespace oe3d::evaluation
