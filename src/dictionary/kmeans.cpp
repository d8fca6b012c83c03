#include "oe3d/dictionary/kmeans.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"

namespace oe3d::dictionary {
namespace {

// Rows per block of the assignment step: the block's (rows x k) product stays in cache.
constexpr Eigen::Index kBlockRows = 512;

[[noreturn]] void Bad(const std::string& field, const std::string& problem) {
    throw InvalidArgument("k-means parameter " + field + ": " + problem);
}

// Squared distance between two rows, accumulated in double: the exact reference every fast path
// is checked against. Eight partial sums in a fixed order (lane i takes coordinates i, i + 8,
// ...), so the compiler can vectorise it and the result is the same on every run.
double ExactDistance(const float* a, const float* b, Eigen::Index d) {
    constexpr int kLanes = 8;
    double partial[kLanes] = {};
    Eigen::Index i = 0;
    for (; i + kLanes <= d; i += kLanes) {
        for (int l = 0; l < kLanes; ++l) {
            const double diff = static_cast<double>(a[i + l]) - static_cast<double>(b[i + l]);
            partial[l] += diff * diff;
        }
    }
    for (int l = 0; i < d; ++i, ++l) {
        const double diff = static_cast<double>(a[i]) - static_cast<double>(b[i]);
        partial[l] += diff * diff;
    }
    return ((partial[0] + partial[1]) + (partial[2] + partial[3])) +
           ((partial[4] + partial[5]) + (partial[6] + partial[7]));
}

void CheckShapes(const FeatureMatrix& words, const FeatureMatrix& features) {
    if (features.rows() > 0 && words.rows() == 0) {
        throw InvalidInput("nearest word: the dictionary has no words");
    }
    if (features.rows() > 0 && words.cols() != features.cols()) {
        throw InvalidArgument("nearest word: words have " + std::to_string(words.cols()) +
                              " dimensions, features " + std::to_string(features.cols()));
    }
}

// For every row of `features`: the nearest word and the exact squared distance to it.
// Fast path: ||x||^2 - 2 x.c + ||c||^2 from one matrix product per block of rows; every word
// whose approximate distance lies within twice the rounding bound of the smallest is then
// compared exactly, so the answer is the brute-force one (ties: lowest index).
//
// When `second` is given, second[i] is a lower bound of the squared distance from row i to
// every word other than its nearest (+infinity with one word).
void Assign(const FeatureMatrix& words, const FeatureMatrix& features, int threads,
            std::vector<int>& nearest, std::vector<double>& distance,
            std::vector<double>* second = nullptr) {
    CheckShapes(words, features);
    const Eigen::Index n = features.rows();
    const Eigen::Index k = words.rows();
    const Eigen::Index d = features.cols();
    nearest.assign(static_cast<std::size_t>(n), 0);
    distance.assign(static_cast<std::size_t>(n), 0.0);
    if (second != nullptr) {
        second->assign(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
    }
    if (n == 0) return;
    const Eigen::VectorXf word_norms = words.rowwise().squaredNorm();
    const float max_word_norm = word_norms.maxCoeff();
    // Forward error of a float dot product of length d, and of the norms, is below
    // (d + 2) u (|x|^2 + |c|^2) with u = 2^-24; 4 (d + 4) u leaves a wide margin.
    const double bound_factor = 4.0 * static_cast<double>(d + 4) * 0x1.0p-24;
    const Eigen::Index blocks = (n + kBlockRows - 1) / kBlockRows;
    ParallelFor(static_cast<std::size_t>(blocks), threads, [&](std::size_t b) {
        const Eigen::Index begin = static_cast<Eigen::Index>(b) * kBlockRows;
        const Eigen::Index rows = std::min(kBlockRows, n - begin);
        const auto block = features.middleRows(begin, rows);
        Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> products =
            block * words.transpose();
        const Eigen::VectorXf row_norms = block.rowwise().squaredNorm();
        for (Eigen::Index r = 0; r < rows; ++r) {
            const float* p = products.row(r).data();
            float best = std::numeric_limits<float>::infinity();
            Eigen::Index best_j = 0;
            for (Eigen::Index j = 0; j < k; ++j) {
                const float approx = word_norms[j] - 2.0f * p[j];
                if (approx < best) {
                    best = approx;
                    best_j = j;
                }
            }
            const double margin =
                2.0 * bound_factor * (static_cast<double>(row_norms[r]) + max_word_norm);
            const float* x = features.row(begin + r).data();
            // Exact comparison among every word that could be the true nearest one.
            double best_exact = ExactDistance(x, words.row(best_j).data(), d);
            Eigen::Index winner = best_j;
            for (Eigen::Index j = 0; j < k; ++j) {
                if (j == best_j) continue;
                const double approx = static_cast<double>(word_norms[j]) - 2.0 * p[j];
                if (approx > static_cast<double>(best) + margin) continue;
                const double exact = ExactDistance(x, words.row(j).data(), d);
                if (exact < best_exact || (exact == best_exact && j < winner)) {
                    best_exact = exact;
                    winner = j;
                }
            }
            nearest[static_cast<std::size_t>(begin + r)] = static_cast<int>(winner);
            distance[static_cast<std::size_t>(begin + r)] = best_exact;
            if (second != nullptr) {
                // Each approximate distance is within margin / 2 of the true one.
                double runner_up = std::numeric_limits<double>::infinity();
                for (Eigen::Index j = 0; j < k; ++j) {
                    if (j == winner) continue;
                    runner_up =
                        std::min(runner_up, static_cast<double>(word_norms[j]) - 2.0 * p[j]);
                }
                (*second)[static_cast<std::size_t>(begin + r)] =
                    static_cast<double>(row_norms[r]) + runner_up - margin;
            }
        }
    });
}

double Sum(const std::vector<double>& values) {
    double sum = 0.0;
    for (const double v : values) sum += v;
    return sum;
}

void CheckData(const FeatureMatrix& data) {
    if (data.cols() == 0 && data.rows() > 0) throw InvalidInput("k-means: rows have no columns");
    if (!data.allFinite()) throw InvalidInput("k-means: data has a non-finite value");
}

}  // namespace

void KMeansParams::Validate() const {
    if (clusters < 1) Bad("clusters", "must be at least 1, got " + std::to_string(clusters));
    if (max_iterations < 0) Bad("max_iterations", "must be >= 0");
    if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
        Bad("tolerance", "must be a finite number >= 0");
    }
    if (threads < 0) Bad("threads", "must be >= 0 (0 = every core)");
}

FeatureMatrix KMeansPlusPlus(const FeatureMatrix& data, const FeatureMatrix& existing, int count,
                             Rng& rng) {
    const Eigen::Index n = data.rows();
    if (count < 0) throw InvalidArgument("k-means++: negative number of centres");
    if (count > n) {
        throw InvalidInput("k-means++: " + std::to_string(count) + " centres asked from " +
                           std::to_string(n) + " rows");
    }
    if (existing.rows() > 0 && existing.cols() != data.cols()) {
        throw InvalidArgument("k-means++: existing centres have another dimension");
    }
    FeatureMatrix chosen(count, data.cols());
    if (count == 0) return chosen;
    // min_d2[i] = squared distance (float) of row i to its nearest centre so far, owner[i].
    // A new centre c cannot be nearer to row i than its owner o when d(c, o) >= 2 d(i, o)
    // (triangle inequality), so such rows are skipped without being read (Elkan 2003's bound,
    // with a margin of 1e-4 for rounding): the result is that of the full scan, much faster
    // once the centres spread out.
    Eigen::VectorXf min_d2 = Eigen::VectorXf::Constant(n, std::numeric_limits<float>::infinity());
    std::vector<int> owner(static_cast<std::size_t>(n), -1);
    std::vector<Eigen::RowVectorXf> centres;  // every centre so far, existing first
    std::vector<float> centre_d2;
    auto absorb = [&](const auto& centre) {
        const int index = static_cast<int>(centres.size());
        centre_d2.resize(centres.size());
        for (std::size_t j = 0; j < centres.size(); ++j) {
            centre_d2[j] = (centres[j] - centre).squaredNorm();
        }
        centres.emplace_back(centre);
        for (Eigen::Index i = 0; i < n; ++i) {
            const int o = owner[static_cast<std::size_t>(i)];
            if (o >= 0 && 4.0f * min_d2[i] * 1.0001f < centre_d2[static_cast<std::size_t>(o)]) {
                continue;
            }
            const float d2 = (data.row(i) - centre).squaredNorm();
            if (d2 < min_d2[i]) {
                min_d2[i] = d2;
                owner[static_cast<std::size_t>(i)] = index;
            }
        }
    };
    for (Eigen::Index e = 0; e < existing.rows(); ++e) absorb(existing.row(e));
    for (int c = 0; c < count; ++c) {
        Eigen::Index pick = 0;
        double total = 0.0;
        if (existing.rows() > 0 || c > 0) {
            for (Eigen::Index i = 0; i < n; ++i) total += static_cast<double>(min_d2[i]);
        }
        if (total > 0.0) {
            const double target = rng.Uniform() * total;
            double cumulative = 0.0;
            Eigen::Index last_positive = -1;
            pick = -1;
            for (Eigen::Index i = 0; i < n; ++i) {
                if (min_d2[i] <= 0.0f) continue;
                last_positive = i;
                cumulative += static_cast<double>(min_d2[i]);
                if (cumulative > target) {
                    pick = i;
                    break;
                }
            }
            if (pick < 0) pick = last_positive;  // rounding left the target at the very end
        } else {
            // No centre yet, or every row coincides with one: a uniform row.
            pick = static_cast<Eigen::Index>(rng.Below(static_cast<std::uint64_t>(n)));
        }
        chosen.row(c) = data.row(pick);
        absorb(chosen.row(c));
    }
    return chosen;
}

KMeansResult Lloyd(const FeatureMatrix& data, FeatureMatrix initial, const KMeansParams& params) {
    params.Validate();
    CheckData(data);
    const Eigen::Index n = data.rows();
    const Eigen::Index k = initial.rows();
    const Eigen::Index d = data.cols();
    if (k < 1) throw InvalidArgument("k-means: no initial centres");
    if (initial.cols() != d) throw InvalidArgument("k-means: initial centres have another width");
    if (k > n) {
        throw InvalidInput("k-means: " + std::to_string(k) + " clusters but only " +
                           std::to_string(n) + " rows");
    }
    KMeansResult result;
    result.centres = std::move(initial);
    std::vector<double> distance, second;
    Assign(result.centres, data, params.threads, result.assignment, distance, &second);
    result.objective = Sum(distance);
    // lower[i]: a lower bound of the distance (not squared) from row i to every centre but its
    // own (Hamerly 2010). A row whose exact distance to its own centre is below it keeps its
    // centre without a search; the result is the full search's.
    std::vector<double> lower(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
        lower[i] = std::sqrt(std::max(0.0, second[static_cast<std::size_t>(i)]));
    }

    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> sums(k, d);
    std::vector<std::int64_t> sizes(static_cast<std::size_t>(k));
    std::vector<int> previous;
    std::vector<char> taken(static_cast<std::size_t>(n));
    std::vector<Eigen::Index> search;
    std::vector<int> sub_nearest;
    std::vector<double> sub_distance, sub_second;
    for (int iteration = 0; iteration < params.max_iterations; ++iteration) {
        // Update: each centre is the mean of its rows (double sums, in row order).
        const FeatureMatrix old_centres = result.centres;
        sums.setZero();
        std::fill(sizes.begin(), sizes.end(), 0);
        for (Eigen::Index i = 0; i < n; ++i) {
            const auto j =
                static_cast<Eigen::Index>(result.assignment[static_cast<std::size_t>(i)]);
            sums.row(j) += data.row(i).cast<double>();
            ++sizes[static_cast<std::size_t>(j)];
        }
        std::fill(taken.begin(), taken.end(), 0);
        for (Eigen::Index j = 0; j < k; ++j) {
            const auto size = sizes[static_cast<std::size_t>(j)];
            if (size > 0) {
                result.centres.row(j) = (sums.row(j) / static_cast<double>(size)).cast<float>();
                continue;
            }
            // Empty cluster: the row farthest from its centre becomes this centre.
            Eigen::Index far = -1;
            for (Eigen::Index i = 0; i < n; ++i) {
                if (taken[static_cast<std::size_t>(i)]) continue;
                if (far < 0 || distance[static_cast<std::size_t>(i)] >
                                   distance[static_cast<std::size_t>(far)]) {
                    far = i;
                }
            }
            taken[static_cast<std::size_t>(far)] = 1;
            result.centres.row(j) = data.row(far);
        }
        // The two largest centre moves: a row's other centres came at most the largest move of
        // a centre other than its own nearer.
        double max_move = 0.0, second_move = 0.0;
        Eigen::Index max_mover = -1;
        for (Eigen::Index j = 0; j < k; ++j) {
            const double move = std::sqrt(
                ExactDistance(old_centres.row(j).data(), result.centres.row(j).data(), d));
            if (move > max_move) {
                second_move = max_move;
                max_move = move;
                max_mover = j;
            } else if (move > second_move) {
                second_move = move;
            }
        }
        previous = result.assignment;
        search.clear();
        for (Eigen::Index i = 0; i < n; ++i) {
            const auto row = static_cast<std::size_t>(i);
            const int own_centre = result.assignment[row];
            lower[row] -= own_centre == max_mover ? second_move : max_move;
            const double own =
                ExactDistance(data.row(i).data(), result.centres.row(own_centre).data(), d);
            distance[row] = own;
            if (!(std::sqrt(own) < lower[row] * (1.0 - 1e-9))) search.push_back(i);
        }
        if (2 * search.size() > static_cast<std::size_t>(n)) {
            // Most rows need a search: search all in place (same answers, no copy).
            Assign(result.centres, data, params.threads, result.assignment, distance, &second);
            for (Eigen::Index i = 0; i < n; ++i) {
                lower[i] = std::sqrt(std::max(0.0, second[static_cast<std::size_t>(i)]));
            }
        } else if (!search.empty()) {
            FeatureMatrix rows(static_cast<Eigen::Index>(search.size()), d);
            for (std::size_t r = 0; r < search.size(); ++r) {
                rows.row(static_cast<Eigen::Index>(r)) = data.row(search[r]);
            }
            Assign(result.centres, rows, params.threads, sub_nearest, sub_distance, &sub_second);
            for (std::size_t r = 0; r < search.size(); ++r) {
                const auto row = static_cast<std::size_t>(search[r]);
                result.assignment[row] = sub_nearest[r];
                distance[row] = sub_distance[r];
                lower[row] = std::sqrt(std::max(0.0, sub_second[r]));
            }
        }
        const double objective = Sum(distance);
        const double improvement = result.objective - objective;
        result.objective = objective;
        result.iterations = iteration + 1;
        if (previous == result.assignment) break;
        if (improvement <= params.tolerance * std::max(objective, 0.0) && improvement >= 0.0) {
            break;
        }
    }
    return result;
}

KMeansResult KMeans(const FeatureMatrix& data, const KMeansParams& params) {
    params.Validate();
    CheckData(data);
    if (params.clusters > data.rows()) {
        throw InvalidInput("k-means: " + std::to_string(params.clusters) + " clusters but only " +
                           std::to_string(data.rows()) + " rows");
    }
    Rng rng(params.seed);
    FeatureMatrix none(0, data.cols());
    FeatureMatrix initial = KMeansPlusPlus(data, none, params.clusters, rng);
    return Lloyd(data, std::move(initial), params);
}

std::vector<int> NearestCentres(const FeatureMatrix& words, const FeatureMatrix& features,
                                int threads) {
    std::vector<int> nearest;
    std::vector<double> distance;
    Assign(words, features, threads, nearest, distance);
    return nearest;
}

double KMeansObjective(const FeatureMatrix& words, const FeatureMatrix& features, int threads) {
    std::vector<int> nearest;
    std::vector<double> distance;
    Assign(words, features, threads, nearest, distance);
    return Sum(distance);
}

Vector NormalisedHistogram(const std::vector<int>& indices, int words) {
    if (words < 0) throw InvalidArgument("histogram: negative number of words");
    Vector histogram = Vector::Zero(words);
    if (indices.empty()) return histogram;
    for (const int index : indices) {
        if (index < 0 || index >= words) {
            throw InvalidArgument("histogram: word index " + std::to_string(index) +
                                  " outside 0.." + std::to_string(words - 1));
        }
        histogram[index] += 1.0f;
    }
    histogram /= static_cast<float>(indices.size());
    return histogram;
}

Vector WordHistogram(const FeatureMatrix& words, const FeatureMatrix& features) {
    return NormalisedHistogram(NearestCentres(words, features), static_cast<int>(words.rows()));
}

}  // namespace oe3d::dictionary
