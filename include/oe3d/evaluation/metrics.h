// Accuracy bookkeeping shared by cross-validation and the simulated teacher.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace oe3d::evaluation {

struct MeanStd {
    double mean = 0.0;
    double std = 0.0;  // sample standard deviation (n - 1 in the denominator); 0 when n < 2
};

MeanStd Summarize(std::span<const double> values);

// Counts of (true category, answer). Answers are category indices or kUnknownAnswer, counted
// in an extra last column.
class ConfusionMatrix {
  public:
    static constexpr int kUnknownAnswer = -1;

    explicit ConfusionMatrix(int categories = 0);

    void Add(int truth, int answer);
    void Merge(const ConfusionMatrix& other);

    int categories() const { return categories_; }
    // Column `categories()` counts unknown answers.
    std::int64_t count(int truth, int answer_column) const;
    std::int64_t Total() const;
    std::int64_t Correct() const;
    // Correct / total (0 for an empty matrix).
    double Accuracy() const;
    // Per true category: correct / its views (0 for a category never asked).
    std::vector<double> PerCategoryAccuracy() const;

  private:
    int categories_ = 0;
    std::vector<std::int64_t> counts_;  // Dim: (categories, categories + 1), row-major
};

}  // namespace oe3d::evaluation
