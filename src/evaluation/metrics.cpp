#include "oe3d/evaluation/metrics.h"

#include <cmath>
#include <string>

#include "oe3d/core/error.h"

namespace oe3d::evaluation {

MeanStd Summarize(std::span<const double> values) {
    MeanStd result;
    if (values.empty()) return result;
    double sum = 0.0;
    for (const double v : values) sum += v;
    result.mean = sum / static_cast<double>(values.size());
    if (values.size() < 2) return result;
    double squares = 0.0;
    for (const double v : values) squares += (v - result.mean) * (v - result.mean);
    result.std = std::sqrt(squares / static_cast<double>(values.size() - 1));
    return result;
}

ConfusionMatrix::ConfusionMatrix(int categories)
    : categories_(categories),
      counts_(static_cast<std::size_t>(categories) * static_cast<std::size_t>(categories + 1), 0) {
    if (categories < 0) throw InvalidArgument("confusion matrix: negative category count");
}

void ConfusionMatrix::Add(int truth, int answer) {
    if (truth < 0 || truth >= categories_ || answer < kUnknownAnswer || answer >= categories_) {
        throw InvalidArgument("confusion matrix: (" + std::to_string(truth) + ", " +
                              std::to_string(answer) + ") out of range");
    }
    const int column = answer == kUnknownAnswer ? categories_ : answer;
    ++counts_[static_cast<std::size_t>(truth) * static_cast<std::size_t>(categories_ + 1) +
              static_cast<std::size_t>(column)];
}

void ConfusionMatrix::Merge(const ConfusionMatrix& other) {
    if (other.categories_ != categories_) {
        throw InvalidArgument("confusion matrix: merging different category counts");
    }
    for (std::size_t i = 0; i < counts_.size(); ++i) counts_[i] += other.counts_[i];
}

std::int64_t ConfusionMatrix::count(int truth, int answer_column) const {
    return counts_[static_cast<std::size_t>(truth) * static_cast<std::size_t>(categories_ + 1) +
                   static_cast<std::size_t>(answer_column)];
}

std::int64_t ConfusionMatrix::Total() const {
    std::int64_t total = 0;
    for (const auto c : counts_) total += c;
    return total;
}

std::int64_t ConfusionMatrix::Correct() const {
    std::int64_t correct = 0;
    for (int c = 0; c < categories_; ++c) correct += count(c, c);
    return correct;
}

double ConfusionMatrix::Accuracy() const {
    const auto total = Total();
    return total == 0 ? 0.0 : static_cast<double>(Correct()) / static_cast<double>(total);
}

std::vector<double> ConfusionMatrix::PerCategoryAccuracy() const {
    std::vector<double> result(static_cast<std::size_t>(categories_), 0.0);
    for (int c = 0; c < categories_; ++c) {
        std::int64_t row = 0;
        for (int a = 0; a <= categories_; ++a) row += count(c, a);
        if (row > 0) {
            result[static_cast<std::size_t>(c)] =
                static_cast<double>(count(c, c)) / static_cast<double>(row);
        }
    }
    return result;
}

}  // namespace oe3d::evaluation
