#include "oe3d/dictionary/kmeans.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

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

// Sixteen floats: GCC lowers it to one AVX-512 register, two AVX ones or four SSE ones.
typedef float Lane __attribute__((vector_size(64)));
constexpr Eigen::Index kLane = 16;
// Rows computed together by the product kernel (they share every load of the words).
constexpr Eigen::Index kKernelRows = 4;
// Word chunks of 16 per pass of the kernel: 4 rows x 6 chunks = 24 accumulators.
constexpr int kMaxChunks = 6;

// The words transposed and padded for the product kernel: chunk c (words 16c .. 16c + 15) is a
// (d x 16) block, row t holding coordinate t of those words; padding words are zero.
struct PackedWords {
    Eigen::Index k = 0, d = 0, chunks = 0;
    std::vector<Lane> lanes;  // Dim: (chunks, d)
    std::vector<Lane> norms;  // Dim: (chunks): |c_j|^2 of the chunk's words; padding +infinity
};

PackedWords Pack(const FeatureMatrix& words) {
    PackedWords packed;
    packed.k = words.rows();
    packed.d = words.cols();
    packed.chunks = (packed.k + kLane - 1) / kLane;
    packed.lanes.assign(static_cast<std::size_t>(packed.chunks * packed.d), Lane{});
    Lane infinite;
    for (int l = 0; l < kLane; ++l) infinite[l] = std::numeric_limits<float>::infinity();
    packed.norms.assign(static_cast<std::size_t>(packed.chunks), infinite);
    for (Eigen::Index j = 0; j < packed.k; ++j) {
        const Eigen::Index c = j / kLane, lane = j % kLane;
        for (Eigen::Index t = 0; t < packed.d; ++t) {
            packed.lanes[static_cast<std::size_t>(c * packed.d + t)][lane] = words(j, t);
        }
        packed.norms[static_cast<std::size_t>(c)][lane] = words.row(j).squaredNorm();
    }
    return packed;
}

// out[r * stride + j] = x_r . c_j (float, summed over coordinates in order) for `rows` <= 4
// rows x and the words of chunks [first, first + Chunks).
template <int Chunks>
void ProductKernel(const PackedWords& words, const float* const* x, Eigen::Index rows,
                   Eigen::Index first, float* out, Eigen::Index stride) {
    Lane acc[kKernelRows][Chunks] = {};
    const Lane* base = words.lanes.data() + first * words.d;
    for (Eigen::Index t = 0; t < words.d; ++t) {
        Lane w[Chunks];
        for (int c = 0; c < Chunks; ++c) w[c] = base[c * words.d + t];
        for (Eigen::Index r = 0; r < kKernelRows; ++r) {
            const float v = x[r][t];
            for (int c = 0; c < Chunks; ++c) acc[r][c] += v * w[c];
        }
    }
    for (Eigen::Index r = 0; r < rows; ++r) {
        for (int c = 0; c < Chunks; ++c) {
            std::memcpy(out + r * stride + (first + c) * kLane, &acc[r][c], sizeof(Lane));
        }
    }
}

// The dot products of `rows` <= 4 rows with every word: out[r * stride + j], j < chunks * 16.
void Products(const PackedWords& words, const float* const* x, Eigen::Index rows, float* out,
              Eigen::Index stride) {
    for (Eigen::Index first = 0; first < words.chunks; first += kMaxChunks) {
        switch (std::min<Eigen::Index>(kMaxChunks, words.chunks - first)) {
            case 1:
                ProductKernel<1>(words, x, rows, first, out, stride);
                break;
            case 2:
                ProductKernel<2>(words, x, rows, first, out, stride);
                break;
            case 3:
                ProductKernel<3>(words, x, rows, first, out, stride);
                break;
            case 4:
                ProductKernel<4>(words, x, rows, first, out, stride);
                break;
            case 5:
                ProductKernel<5>(words, x, rows, first, out, stride);
                break;
            default:
                ProductKernel<6>(words, x, rows, first, out, stride);
                break;
        }
    }
}

// For every row of `features`: the nearest word and the exact squared distance to it.
// Fast path: ||c||^2 - 2 x.c (+ ||x||^2) from float dot products; every word whose approximate
// distance lies within twice the rounding bound of the smallest is then compared exactly, so
// the answer is the brute-force one (ties: lowest index). The bound holds for any order of the
// float sums, so the products come from a kernel of our own (words packed once per call).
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
    const PackedWords packed = Pack(words);
    float max_word_norm = 0.0f;
    for (Eigen::Index j = 0; j < k; ++j) {
        max_word_norm =
            std::max(max_word_norm, packed.norms[static_cast<std::size_t>(j / kLane)][j % kLane]);
    }
    // Forward error of a float dot product of length d, and of the norms, is below
    // (d + 2) u (|x|^2 + |c|^2) with u = 2^-24; 4 (d + 4) u leaves a wide margin.
    const double bound_factor = 4.0 * static_cast<double>(d + 4) * 0x1.0p-24;
    const Eigen::Index stride = packed.chunks * kLane;
    const Eigen::Index blocks = (n + kBlockRows - 1) / kBlockRows;
    const Lane* norm_lanes = packed.norms.data();
    ParallelFor(static_cast<std::size_t>(blocks), threads, [&](std::size_t b) {
        const Eigen::Index begin = static_cast<Eigen::Index>(b) * kBlockRows;
        const Eigen::Index end = std::min(n, begin + kBlockRows);
        std::vector<Lane> scratch(static_cast<std::size_t>(kKernelRows * packed.chunks));
        float* products = reinterpret_cast<float*>(scratch.data());
        for (Eigen::Index r0 = begin; r0 < end; r0 += kKernelRows) {
            const Eigen::Index rows = std::min(kKernelRows, end - r0);
            const float* x[kKernelRows];
            for (Eigen::Index r = 0; r < kKernelRows; ++r) {
                x[r] = features.row(r0 + std::min(r, rows - 1)).data();
            }
            Products(packed, x, rows, products, stride);
            for (Eigen::Index r = 0; r < rows; ++r) {
                const auto row = static_cast<std::size_t>(r0 + r);
                Lane* approx = reinterpret_cast<Lane*>(products + r * stride);
                // approx_j = |c_j|^2 - 2 x.c_j (padding words: +infinity), and its minimum.
                Lane low = norm_lanes[0] - 2.0f * approx[0];
                approx[0] = low;
                for (Eigen::Index c = 1; c < packed.chunks; ++c) {
                    approx[c] = norm_lanes[c] - 2.0f * approx[c];
                    low = approx[c] < low ? approx[c] : low;
                }
                float best = low[0];
                for (int l = 1; l < kLane; ++l) best = std::min(best, low[l]);
                const double row_norm = static_cast<double>(features.row(r0 + r).squaredNorm());
                const double margin = 2.0 * bound_factor * (row_norm + max_word_norm);
                // Candidates: every word within the margin of the smallest (the threshold
                // rounded up to a float, so no word the double test keeps is left out).
                const float threshold =
                    std::nextafter(static_cast<float>(static_cast<double>(best) + margin),
                                   std::numeric_limits<float>::infinity());
                double best_exact = std::numeric_limits<double>::infinity();
                Eigen::Index winner = 0;
                for (Eigen::Index c = 0; c < packed.chunks; ++c) {
                    const auto keep = approx[c] <= threshold;
                    bool any = false;
                    for (int l = 0; l < kLane; ++l) any |= keep[l] != 0;
                    if (!any) continue;
                    for (int l = 0; l < kLane; ++l) {
                        const Eigen::Index j = c * kLane + l;
                        if (keep[l] == 0 || j >= k) continue;
                        const double exact = ExactDistance(x[r], words.row(j).data(), d);
                        if (exact < best_exact) {  // ascending j: ties keep the lowest index
                            best_exact = exact;
                            winner = j;
                        }
                    }
                }
                nearest[row] = static_cast<int>(winner);
                distance[row] = best_exact;
                if (second != nullptr) {
                    // Each approximate distance is within margin / 2 of the true one. The
                    // smallest over the other words (padding words are +infinity).
                    approx[winner / kLane][winner % kLane] = std::numeric_limits<float>::infinity();
                    Lane others = approx[0];
                    for (Eigen::Index c = 1; c < packed.chunks; ++c) {
                        others = approx[c] < others ? approx[c] : others;
                    }
                    float runner_up = others[0];
                    for (int l = 1; l < kLane; ++l) runner_up = std::min(runner_up, others[l]);
                    (*second)[row] = row_norm + static_cast<double>(runner_up) - margin;
                }
            }
        }
    });
}

double Sum(const std::vector<double>& values) {
    double sum = 0.0;
    for (const double v : values) sum += v;
    return sum;
}

// True when every value is finite: x - x is 0 for a finite x and NaN for an infinite or NaN
// one, so the sum is 0 exactly when all are (one vectorised pass; Eigen's allFinite took 4% of
// a cross-validation).
bool AllFinite(const FeatureMatrix& data) {
    const float* values = data.data();
    const Eigen::Index size = data.size();
    float sum[kLane] = {};
    Eigen::Index i = 0;
    for (; i + kLane <= size; i += kLane) {
        for (int l = 0; l < kLane; ++l) sum[l] += values[i + l] - values[i + l];
    }
    float total = 0.0f;
    for (; i < size; ++i) total += values[i] - values[i];
    for (int l = 0; l < kLane; ++l) total += sum[l];
    return total == 0.0f;
}

void CheckData(const FeatureMatrix& data) {
    if (data.cols() == 0 && data.rows() > 0) throw InvalidInput("k-means: rows have no columns");
    if (!AllFinite(data)) throw InvalidInput("k-means: data has a non-finite value");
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
    //
    // Second bound, also without reading the row: |x - c| >= | |x| - |c| |. The norms are taken
    // in double; with a relative slack of 1e-6 on the norms and 1e-4 on the float distance
    // (whose rounding error is below (d + 3) 2^-24 of itself: its terms are all positive), a
    // row is skipped only when its float distance to c could not be below min_d2.
    std::vector<double> norms(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
        norms[static_cast<std::size_t>(i)] = std::sqrt(data.row(i).cast<double>().squaredNorm());
    }
    std::vector<Eigen::RowVectorXf> centres;  // every centre so far, existing first
    std::vector<float> centre_d2;
    auto absorb = [&](const auto& centre) {
        const int index = static_cast<int>(centres.size());
        centre_d2.resize(centres.size());
        for (std::size_t j = 0; j < centres.size(); ++j) {
            centre_d2[j] = (centres[j] - centre).squaredNorm();
        }
        centres.emplace_back(centre);
        const double centre_norm = std::sqrt(centre.template cast<double>().squaredNorm());
        for (Eigen::Index i = 0; i < n; ++i) {
            const int o = owner[static_cast<std::size_t>(i)];
            if (o >= 0 && 4.0f * min_d2[i] * 1.0001f < centre_d2[static_cast<std::size_t>(o)]) {
                continue;
            }
            if (o >= 0) {
                const double x_norm = norms[static_cast<std::size_t>(i)];
                const double gap = std::abs(x_norm - centre_norm) - 1e-6 * (x_norm + centre_norm);
                if (gap > 0.0 &&
                    gap * gap * (1.0 - 1e-4) > static_cast<double>(min_d2[i]) + 1e-30) {
                    continue;
                }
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

namespace {

// Lloyd's iterations on data already checked (CheckData) with valid params.
KMeansResult CheckedLloyd(const FeatureMatrix& data, FeatureMatrix initial,
                          const KMeansParams& params) {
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
    // is_mean[j]: centre j is the mean of its rows as they are now (no row joined or left it
    // since that mean was taken), so the update would give it the same bits: it is skipped.
    std::vector<char> is_mean(static_cast<std::size_t>(k), 0), recompute(k), unchanged(k);
    for (int iteration = 0; iteration < params.max_iterations; ++iteration) {
        // Update: each centre is the mean of its rows (double sums, in row order).
        const FeatureMatrix old_centres = result.centres;
        std::fill(sizes.begin(), sizes.end(), 0);
        for (const int j : result.assignment) ++sizes[static_cast<std::size_t>(j)];
        bool any = false;
        for (Eigen::Index j = 0; j < k; ++j) {
            const auto jj = static_cast<std::size_t>(j);
            recompute[jj] = !is_mean[jj] && sizes[jj] > 0;
            if (recompute[jj]) sums.row(j).setZero();
            any = any || recompute[jj];
        }
        for (Eigen::Index i = 0; any && i < n; ++i) {
            const auto j = result.assignment[static_cast<std::size_t>(i)];
            if (recompute[static_cast<std::size_t>(j)]) sums.row(j) += data.row(i).cast<double>();
        }
        std::fill(taken.begin(), taken.end(), 0);
        for (Eigen::Index j = 0; j < k; ++j) {
            const auto size = sizes[static_cast<std::size_t>(j)];
            is_mean[static_cast<std::size_t>(j)] = size > 0;
            if (size > 0) {
                if (recompute[static_cast<std::size_t>(j)]) {
                    result.centres.row(j) = (sums.row(j) / static_cast<double>(size)).cast<float>();
                }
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
            unchanged[static_cast<std::size_t>(j)] =
                std::memcmp(old_centres.row(j).data(), result.centres.row(j).data(),
                            sizeof(float) * static_cast<std::size_t>(d)) == 0;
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
            // distance[row] is the exact distance to own_centre as it was: the same bits when
            // that centre did not move.
            const double own =
                unchanged[static_cast<std::size_t>(own_centre)]
                    ? distance[row]
                    : ExactDistance(data.row(i).data(), result.centres.row(own_centre).data(), d);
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
        for (Eigen::Index i = 0; i < n; ++i) {
            const auto row = static_cast<std::size_t>(i);
            if (previous[row] != result.assignment[row]) {
                is_mean[static_cast<std::size_t>(previous[row])] = 0;
                is_mean[static_cast<std::size_t>(result.assignment[row])] = 0;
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

}  // namespace

KMeansResult Lloyd(const FeatureMatrix& data, FeatureMatrix initial, const KMeansParams& params) {
    params.Validate();
    CheckData(data);
    return CheckedLloyd(data, std::move(initial), params);
}

namespace {

// KMeans' inputs, as far as they decide its result (threads do not): the data by two 64-bit
// hashes of its bytes and its shape.
struct MemoKey {
    std::uint64_t hash[2] = {};
    Eigen::Index rows = 0, cols = 0;
    int clusters = 0, max_iterations = 0;
    double tolerance = 0.0;
    std::uint64_t seed = 0;

    bool operator==(const MemoKey& other) const {
        return hash[0] == other.hash[0] && hash[1] == other.hash[1] && rows == other.rows &&
               cols == other.cols && clusters == other.clusters &&
               max_iterations == other.max_iterations && tolerance == other.tolerance &&
               seed == other.seed;
    }
};

// Two independent multiply-rotate hashes over the data's 32-bit words (not cryptographic).
MemoKey KeyOf(const FeatureMatrix& data, const KMeansParams& params) {
    MemoKey key;
    const auto* words = reinterpret_cast<const std::uint32_t*>(data.data());
    const auto count = static_cast<std::size_t>(data.size());
    std::uint64_t a = 0x9e3779b97f4a7c15ull, b = 0xc2b2ae3d27d4eb4full;
    std::size_t i = 0;
    for (; i + 2 <= count; i += 2) {
        const std::uint64_t w = words[i] | (static_cast<std::uint64_t>(words[i + 1]) << 32);
        a = ((a ^ w) * 0xff51afd7ed558ccdull);
        a ^= a >> 29;
        b = ((b + w) * 0xc4ceb9fe1a85ec53ull);
        b ^= b >> 31;
    }
    if (i < count) {
        a = (a ^ words[i]) * 0xff51afd7ed558ccdull;
        b = (b + words[i]) * 0xc4ceb9fe1a85ec53ull;
    }
    key.hash[0] = a ^ (a >> 33);
    key.hash[1] = b ^ (b >> 29);
    key.rows = data.rows();
    key.cols = data.cols();
    key.clusters = params.clusters;
    key.max_iterations = params.max_iterations;
    key.tolerance = params.tolerance;
    key.seed = params.seed;
    return key;
}

std::size_t BytesOf(const KMeansResult& result) {
    return sizeof(float) * static_cast<std::size_t>(result.centres.size()) +
           sizeof(int) * result.assignment.size() + sizeof(KMeansResult);
}

// The results of recent KMeans calls, least recently used first out, within a byte budget.
class Memo {
  public:
    void SetCapacity(std::size_t bytes) {
        std::lock_guard lock(mutex_);
        capacity_ = bytes;
        Trim();
    }
    bool enabled() const {
        std::lock_guard lock(mutex_);
        return capacity_ > 0;
    }
    std::shared_ptr<const KMeansResult> Find(const MemoKey& key) {
        std::lock_guard lock(mutex_);
        for (auto it = entries_.begin(); it != entries_.end(); ++it) {
            if (it->first == key) {
                entries_.splice(entries_.end(), entries_, it);  // most recently used
                ++stats_.hits;
                return entries_.back().second;
            }
        }
        ++stats_.misses;
        return nullptr;
    }
    void Store(const MemoKey& key, std::shared_ptr<const KMeansResult> result) {
        std::lock_guard lock(mutex_);
        if (BytesOf(*result) > capacity_) return;
        for (const auto& entry : entries_) {
            if (entry.first == key) return;  // a concurrent call of the same key stored it
        }
        used_ += BytesOf(*result);
        entries_.emplace_back(key, std::move(result));
        Trim();
    }
    KMeansMemoStats Stats() const {
        std::lock_guard lock(mutex_);
        KMeansMemoStats stats = stats_;
        stats.entries = entries_.size();
        stats.bytes = used_;
        stats.capacity = capacity_;
        return stats;
    }

  private:
    void Trim() {
        while (used_ > capacity_ && !entries_.empty()) {
            used_ -= BytesOf(*entries_.front().second);
            entries_.pop_front();
        }
    }

    mutable std::mutex mutex_;
    std::size_t capacity_ = 0, used_ = 0;
    std::list<std::pair<MemoKey, std::shared_ptr<const KMeansResult>>> entries_;
    KMeansMemoStats stats_;
};

Memo& TheMemo() {
    static Memo memo;
    return memo;
}

}  // namespace

void SetKMeansMemo(std::size_t bytes) { TheMemo().SetCapacity(bytes); }

KMeansMemoStats GetKMeansMemoStats() { return TheMemo().Stats(); }

KMeansMemoScope::KMeansMemoScope(std::size_t bytes) : previous_(TheMemo().Stats().capacity) {
    SetKMeansMemo(std::max(bytes, previous_));
}

KMeansMemoScope::~KMeansMemoScope() { SetKMeansMemo(previous_); }

KMeansResult KMeans(const FeatureMatrix& data, const KMeansParams& params) {
    params.Validate();
    CheckData(data);
    if (params.clusters > data.rows()) {
        throw InvalidInput("k-means: " + std::to_string(params.clusters) + " clusters but only " +
                           std::to_string(data.rows()) + " rows");
    }
    Memo& memo = TheMemo();
    std::optional<MemoKey> key;
    if (memo.enabled()) {
        key = KeyOf(data, params);
        if (const auto found = memo.Find(*key)) return *found;
    }
    Rng rng(params.seed);
    FeatureMatrix none(0, data.cols());
    FeatureMatrix initial = KMeansPlusPlus(data, none, params.clusters, rng);
    KMeansResult result = CheckedLloyd(data, std::move(initial), params);
    if (key) memo.Store(*key, std::make_shared<const KMeansResult>(result));
    return result;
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
