#include "oe3d/evaluation/progress.h"

#include <exception>
#include <utility>

namespace oe3d::evaluation {

ProgressCounter::ProgressCounter(ProgressCallback callback, std::string_view unit,
                                 std::size_t total)
    : callback_(std::move(callback)),
      unit_(unit),
      total_(total),
      start_(std::chrono::steady_clock::now()) {}

void ProgressCounter::Finished(std::size_t index, double score) { Report(index, score, {}); }

void ProgressCounter::Failed(std::size_t index, std::string_view error) {
    Report(index, -1.0, error);
}

void ProgressCounter::Report(std::size_t index, double score, std::string_view error) {
    std::lock_guard lock(mutex_);
    ++done_;
    if (!callback_) return;
    ProgressStep step;
    step.unit = unit_;
    step.index = index;
    step.done = done_;
    step.total = total_;
    step.elapsed_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    step.remaining_seconds = step.elapsed_seconds / static_cast<double>(done_) *
                             static_cast<double>(total_ > done_ ? total_ - done_ : 0);
    step.score = score;
    step.error = error;
    try {
        callback_(step);
    } catch (const std::exception&) {
        // Reporting never stops an evaluation.
    }
}

}  // namespace oe3d::evaluation
