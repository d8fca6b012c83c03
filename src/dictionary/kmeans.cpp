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

void CheckShapes(FeatureMatrixRef words, const FeatureMatrix& features) {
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

PackedWords Pack(FeatureMatrixRef words) {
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

// ExactDistance of rows a[r] to rows b[r] for r < Rows at once: each row's eight partial sums
// in ExactDistance's order (the same bits), the Rows dependency chains interleaved.
template <int Rows>
void ExactDistances(const float* const* a, const float* const* b, Eigen::Index d, double* out) {
    typedef float Floats __attribute__((vector_size(32)));
    typedef double Doubles __attribute__((vector_size(64)));
    constexpr int kLanes = 8;
    Doubles partial[Rows] = {};
    Eigen::Index i = 0;
    for (; i + kLanes <= d; i += kLanes) {
        for (int r = 0; r < Rows; ++r) {
            Floats x, y;
            std::memcpy(&x, a[r] + i, sizeof(x));
            std::memcpy(&y, b[r] + i, sizeof(y));
            const Doubles diff =
                __builtin_convertvector(x, Doubles) - __builtin_convertvector(y, Doubles);
            partial[r] += diff * diff;
        }
    }
    for (int r = 0; r < Rows; ++r) {
        double p[kLanes];
        std::memcpy(p, &partial[r], sizeof(p));
        for (int l = 0; i + l < d; ++l) {
            const double diff = static_cast<double>(a[r][i + l]) - static_cast<double>(b[r][i + l]);
            p[l] += diff * diff;
        }
        out[r] = ((p[0] + p[1]) + (p[2] + p[3])) + ((p[4] + p[5]) + (p[6] + p[7]));
    }
}

// The nearest word of any row and the exact squared distance to it, for one set of words.
// Fast path: ||c||^2 - 2 x.c (+ ||x||^2) from float dot products; every word whose approximate
// distance lies within twice the rounding bound of the smallest is then compared exactly, so
// the answer is the brute-force one (ties: lowest index). The bound holds for any order of the
// float sums, so the products come from a kernel of our own (words packed once).
class NearestSearch {
  public:
    explicit NearestSearch(FeatureMatrixRef words) : words_(words), packed_(Pack(words)) {
        for (Eigen::Index j = 0; j < words.rows(); ++j) {
            max_word_norm_ = std::max(
                max_word_norm_, packed_.norms[static_cast<std::size_t>(j / kLane)][j % kLane]);
        }
    }

    // Scratch of one caller (thread) of Search.
    std::vector<Lane> Scratch() const {
        return std::vector<Lane>(static_cast<std::size_t>(kKernelRows * packed_.chunks));
    }

    // For the rows x[r], r < rows <= 4: nearest[r], distance[r] (exact), and when `second` is
    // given a lower bound of the squared distance to every word other than the nearest
    // (+infinity with one word).
    void Search(const float* const* x, Eigen::Index rows, int* nearest, double* distance,
                double* second, std::vector<Lane>& scratch) const {
        const Eigen::Index k = words_.rows();
        const Eigen::Index d = words_.cols();
        // Forward error of a float dot product of length d, and of the norms, is below
        // (d + 2) u (|x|^2 + |c|^2) with u = 2^-24; 4 (d + 4) u leaves a wide margin.
        const double bound_factor = 4.0 * static_cast<double>(d + 4) * 0x1.0p-24;
        const Eigen::Index stride = packed_.chunks * kLane;
        const Lane* norm_lanes = packed_.norms.data();
        float* products = reinterpret_cast<float*>(scratch.data());
        const float* padded[kKernelRows];
        for (Eigen::Index r = 0; r < kKernelRows; ++r) padded[r] = x[std::min(r, rows - 1)];
        Products(packed_, padded, rows, products, stride);
        for (Eigen::Index r = 0; r < rows; ++r) {
            Lane* approx = reinterpret_cast<Lane*>(products + r * stride);
            // approx_j = |c_j|^2 - 2 x.c_j (padding words: +infinity), and its minimum.
            Lane low = norm_lanes[0] - 2.0f * approx[0];
            approx[0] = low;
            for (Eigen::Index c = 1; c < packed_.chunks; ++c) {
                approx[c] = norm_lanes[c] - 2.0f * approx[c];
                low = approx[c] < low ? approx[c] : low;
            }
            float best = low[0];
            for (int l = 1; l < kLane; ++l) best = std::min(best, low[l]);
            const double row_norm =
                static_cast<double>(Eigen::Map<const Eigen::RowVectorXf>(x[r], d).squaredNorm());
            const double margin = 2.0 * bound_factor * (row_norm + max_word_norm_);
            // Candidates: every word within the margin of the smallest (the threshold rounded
            // up to a float, so no word the double test keeps is left out).
            const float threshold =
                std::nextafter(static_cast<float>(static_cast<double>(best) + margin),
                               std::numeric_limits<float>::infinity());
            double best_exact = std::numeric_limits<double>::infinity();
            Eigen::Index winner = 0;
            for (Eigen::Index c = 0; c < packed_.chunks; ++c) {
                const auto keep = approx[c] <= threshold;
                bool any = false;
                for (int l = 0; l < kLane; ++l) any |= keep[l] != 0;
                if (!any) continue;
                for (int l = 0; l < kLane; ++l) {
                    const Eigen::Index j = c * kLane + l;
                    if (keep[l] == 0 || j >= k) continue;
                    const double exact = ExactDistance(x[r], words_.row(j).data(), d);
                    if (exact < best_exact) {  // ascending j: ties keep the lowest index
                        best_exact = exact;
                        winner = j;
                    }
                }
            }
            nearest[r] = static_cast<int>(winner);
            distance[r] = best_exact;
            if (second != nullptr) {
                // Each approximate distance is within margin / 2 of the true one. The smallest
                // over the other words (padding words are +infinity).
                approx[winner / kLane][winner % kLane] = std::numeric_limits<float>::infinity();
                Lane others = approx[0];
                for (Eigen::Index c = 1; c < packed_.chunks; ++c) {
                    others = approx[c] < others ? approx[c] : others;
                }
                float runner_up = others[0];
                for (int l = 1; l < kLane; ++l) runner_up = std::min(runner_up, others[l]);
                second[r] = row_norm + static_cast<double>(runner_up) - margin;
            }
        }
    }

  private:
    FeatureMatrixRef words_;
    PackedWords packed_;
    float max_word_norm_ = 0.0f;
};

// For every row of `features`: the nearest word and the exact squared distance to it
// (NearestSearch), and when `second` is given second[i], a lower bound of the squared distance
// from row i to every word other than its nearest.
void Assign(FeatureMatrixRef words, const FeatureMatrix& features, int threads,
            std::vector<int>& nearest, std::vector<double>& distance,
            std::vector<double>* second = nullptr) {
    CheckShapes(words, features);
    const Eigen::Index n = features.rows();
    nearest.assign(static_cast<std::size_t>(n), 0);
    distance.assign(static_cast<std::size_t>(n), 0.0);
    if (second != nullptr) {
        second->assign(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
    }
    if (n == 0) return;
    const NearestSearch search(words);
    const Eigen::Index blocks = (n + kBlockRows - 1) / kBlockRows;
    ParallelFor(static_cast<std::size_t>(blocks), threads, [&](std::size_t b) {
        const Eigen::Index begin = static_cast<Eigen::Index>(b) * kBlockRows;
        const Eigen::Index end = std::min(n, begin + kBlockRows);
        std::vector<Lane> scratch = search.Scratch();
        for (Eigen::Index r0 = begin; r0 < end; r0 += kKernelRows) {
            const Eigen::Index rows = std::min(kKernelRows, end - r0);
            const float* x[kKernelRows];
            for (Eigen::Index r = 0; r < rows; ++r) x[r] = features.row(r0 + r).data();
            const auto first = static_cast<std::size_t>(r0);
            search.Search(x, rows, nearest.data() + first, distance.data() + first,
                          second == nullptr ? nullptr : second->data() + first, scratch);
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
    // prefix[i] = min_d2[0] + ... + min_d2[i] (double, in row order).
    std::vector<double> prefix(static_cast<std::size_t>(n));
    for (Eigen::Index e = 0; e < existing.rows(); ++e) absorb(existing.row(e));
    for (int c = 0; c < count; ++c) {
        Eigen::Index pick = 0;
        double total = 0.0;
        Eigen::Index last_positive = -1;
        if (existing.rows() > 0 || c > 0) {
            for (Eigen::Index i = 0; i < n; ++i) {
                total += static_cast<double>(min_d2[i]);
                prefix[static_cast<std::size_t>(i)] = total;
                if (min_d2[i] > 0.0f) last_positive = i;
            }
        }
        if (total > 0.0) {
            // The first row whose running sum exceeds the target (a row with min_d2 = 0 leaves
            // the sum as it was, so it is never the first), else the last positive row when
            // rounding left the target at the very end.
            const double target = rng.Uniform() * total;
            const auto first = std::upper_bound(prefix.begin(), prefix.end(), target);
            pick = first == prefix.end() ? last_positive : first - prefix.begin();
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

// Asks for the cache lines of one row.
void Prefetch(const float* row, Eigen::Index d) {
    constexpr Eigen::Index kLineFloats = 16;
    for (Eigen::Index t = 0; t < d; t += kLineFloats) __builtin_prefetch(row + t);
    __builtin_prefetch(row + d - 1);
}

using SumMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// sums.row(j) += row (in double), sizes[j] += 1.
void Accumulate(const float* row, Eigen::Index d, int j, SumMatrix& sums,
                std::vector<std::int64_t>& sizes) {
    double* sum = sums.row(j).data();
    for (Eigen::Index t = 0; t < d; ++t) sum[t] += static_cast<double>(row[t]);
    ++sizes[static_cast<std::size_t>(j)];
}

// Lloyd's iterations on data already checked (CheckData) with valid params.
//
// Each iteration is one update (each centre the mean of its rows: double sums in row order)
// and one pass over the rows in blocks of kPassRows that, per block: lowers each row's bound,
// takes the exact distance to its own (moved) centre, searches every word for the rows whose
// bound fails (Hamerly 2010), and adds the block's rows to the next update's sums, in row
// order. The result is a plain Lloyd's with a full search per iteration, bit for bit: the
// bounds only skip searches whose answer they prove, and the sums are the same additions in
// the same order (also for a centre whose rows did not change: the same mean again).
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
    // own. A row whose exact distance to its own centre is below it keeps its centre.
    std::vector<double> lower(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
        lower[i] = std::sqrt(std::max(0.0, second[static_cast<std::size_t>(i)]));
    }
    // Dim: (k, d): the sums of each centre's rows for the next update, and their counts.
    SumMatrix sums = SumMatrix::Zero(k, d);
    std::vector<std::int64_t> sizes(static_cast<std::size_t>(k), 0);
    for (Eigen::Index i = 0; i < n; ++i) {
        Accumulate(data.row(i).data(), d, result.assignment[static_cast<std::size_t>(i)], sums,
                   sizes);
    }

    constexpr Eigen::Index kPassRows = 256;  // a block's rows stay in cache through the pass
    std::vector<char> taken(static_cast<std::size_t>(n));
    std::vector<char> unchanged(static_cast<std::size_t>(k));
    std::vector<Eigen::Index> measure, search;
    std::vector<Lane> scratch;
    FeatureMatrix old_centres;
    for (int iteration = 0; iteration < params.max_iterations; ++iteration) {
        // Update.
        old_centres = result.centres;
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

        // The pass.
        const NearestSearch nearest(result.centres);
        if (scratch.empty()) scratch = nearest.Scratch();
        sums.setZero();
        std::fill(sizes.begin(), sizes.end(), 0);
        bool changed = false;
        for (Eigen::Index begin = 0; begin < n; begin += kPassRows) {
            const Eigen::Index end = std::min(n, begin + kPassRows);
            // distance[i] is the exact distance to the centre as it was: the same bits when
            // that centre did not move; the others are measured four at a time.
            measure.clear();
            for (Eigen::Index i = begin; i < end; ++i) {
                const int own = result.assignment[static_cast<std::size_t>(i)];
                lower[static_cast<std::size_t>(i)] -= own == max_mover ? second_move : max_move;
                if (!unchanged[static_cast<std::size_t>(own)]) measure.push_back(i);
            }
            std::size_t m = 0;
            for (; m + kKernelRows <= measure.size(); m += kKernelRows) {
                const float* rows[kKernelRows];
                const float* centres[kKernelRows];
                double exact[kKernelRows];
                for (Eigen::Index r = 0; r < kKernelRows; ++r) {
                    const Eigen::Index i = measure[m + static_cast<std::size_t>(r)];
                    rows[r] = data.row(i).data();
                    centres[r] =
                        result.centres.row(result.assignment[static_cast<std::size_t>(i)]).data();
                }
                ExactDistances<kKernelRows>(rows, centres, d, exact);
                for (Eigen::Index r = 0; r < kKernelRows; ++r) {
                    distance[static_cast<std::size_t>(measure[m + static_cast<std::size_t>(r)])] =
                        exact[r];
                }
            }
            for (; m < measure.size(); ++m) {
                const Eigen::Index i = measure[m];
                distance[static_cast<std::size_t>(i)] = ExactDistance(
                    data.row(i).data(),
                    result.centres.row(result.assignment[static_cast<std::size_t>(i)]).data(), d);
            }
            search.clear();
            for (Eigen::Index i = begin; i < end; ++i) {
                const auto row = static_cast<std::size_t>(i);
                if (!(std::sqrt(distance[row]) < lower[row] * (1.0 - 1e-9))) search.push_back(i);
            }
            for (std::size_t s = 0; s < search.size(); s += kKernelRows) {
                const auto rows = static_cast<Eigen::Index>(
                    std::min<std::size_t>(kKernelRows, search.size() - s));
                const float* x[kKernelRows];
                int found[kKernelRows];
                double exact[kKernelRows], runner_up[kKernelRows];
                for (Eigen::Index r = 0; r < rows; ++r) {
                    x[r] = data.row(search[s + static_cast<std::size_t>(r)]).data();
                }
                nearest.Search(x, rows, found, exact, runner_up, scratch);
                for (Eigen::Index r = 0; r < rows; ++r) {
                    const auto row =
                        static_cast<std::size_t>(search[s + static_cast<std::size_t>(r)]);
                    changed = changed || result.assignment[row] != found[r];
                    result.assignment[row] = found[r];
                    distance[row] = exact[r];
                    lower[row] = std::sqrt(std::max(0.0, runner_up[r]));
                }
            }
            for (Eigen::Index i = begin; i < end; ++i) {
                Accumulate(data.row(i).data(), d, result.assignment[static_cast<std::size_t>(i)],
                           sums, sizes);
                // The next block's row, on its way while this block is finished (the pass
                // waits for memory, not arithmetic, without it).
                if (i + kPassRows < n) Prefetch(data.row(i + kPassRows).data(), d);
            }
        }
        const double objective = Sum(distance);
        const double improvement = result.objective - objective;
        result.objective = objective;
        result.iterations = iteration + 1;
        if (!changed) break;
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

std::vector<int> NearestCentres(FeatureMatrixRef words, const FeatureMatrix& features,
                                int threads) {
    std::vector<int> nearest;
    std::vector<double> distance;
    Assign(words, features, threads, nearest, distance);
    return nearest;
}

double KMeansObjective(FeatureMatrixRef words, const FeatureMatrix& features, int threads) {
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

Vector WordHistogram(FeatureMatrixRef words, const FeatureMatrix& features) {
    return NormalisedHistogram(NearestCentres(words, features), static_cast<int>(words.rows()));
}

}  // namespace oe3d::dictionary
