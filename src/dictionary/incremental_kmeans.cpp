#include "oe3d/dictionary/incremental_kmeans.h"

#include <cmath>
#include <limits>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/dictionary/kmeans.h"

namespace oe3d::dictionary {
namespace {

constexpr char kTag[] = "OEIK";
constexpr std::uint32_t kVersion = 2;  // 1 is written unless the rule is kBounded

// All rows of the views, in order, as one matrix. Throws InvalidInput when widths differ.
FeatureMatrix Stack(std::span<const FeatureMatrix> first, std::span<const FeatureMatrix> second,
                    Eigen::Index width) {
    Eigen::Index rows = 0;
    for (const auto* part : {&first, &second}) {
        for (const auto& view : *part) {
            if (view.rows() == 0) continue;
            if (width < 0) width = view.cols();
            if (view.cols() != width) {
                throw InvalidInput("category dictionary: a view has " +
                                   std::to_string(view.cols()) + " feature dimensions, expected " +
                                   std::to_string(width));
            }
            rows += view.rows();
        }
    }
    FeatureMatrix data(rows, std::max<Eigen::Index>(width, 0));
    Eigen::Index at = 0;
    for (const auto* part : {&first, &second}) {
        for (const auto& view : *part) {
            if (view.rows() == 0) continue;
            data.middleRows(at, view.rows()) = view;
            at += view.rows();
        }
    }
    return data;
}

KMeansParams LloydParams(const IncrementalKMeansParams& params, int clusters, std::uint64_t seed) {
    KMeansParams kmeans;
    kmeans.clusters = clusters;
    kmeans.max_iterations = params.max_iterations;
    kmeans.tolerance = params.tolerance;
    kmeans.seed = seed;
    kmeans.threads = params.threads;
    return kmeans;
}

std::vector<std::int64_t> ClusterSizes(const std::vector<int>& assignment, Eigen::Index k) {
    std::vector<std::int64_t> sizes(static_cast<std::size_t>(k), 0);
    for (const int j : assignment) ++sizes[static_cast<std::size_t>(j)];
    return sizes;
}

}  // namespace

void IncrementalKMeansParams::Validate() const {
    auto bad = [](const std::string& field, const std::string& problem) {
        throw InvalidArgument("category dictionary parameter " + field + ": " + problem);
    };
    if (max_words < 1) bad("max_words", "must be at least 1, got " + std::to_string(max_words));
    if (rule != UpdateRule::kRecluster && rule != UpdateRule::kSequential &&
        rule != UpdateRule::kSummary && rule != UpdateRule::kBounded) {
        bad("rule", "unknown update rule");
    }
    if (max_iterations < 0) bad("max_iterations", "must be >= 0");
    if (restarts < 0) bad("restarts", "must be >= 0");
    if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
        bad("tolerance", "must be a finite number >= 0");
    }
    if (threads < 0) bad("threads", "must be >= 0 (0 = every core)");
    if (recluster_features < 1) {
        bad("recluster_features", "must be at least 1, got " + std::to_string(recluster_features));
    }
}

IncrementalKMeans::IncrementalKMeans(const IncrementalKMeansParams& params)
    : params_(params), rng_(params.seed) {
    params_.Validate();
}

void IncrementalKMeans::Create(std::span<const FeatureMatrix> views) {
    if (!empty()) throw InvalidArgument("category dictionary: already created");
    OwnWords();
    const FeatureMatrix data = Stack(views, {}, -1);
    if (data.rows() == 0) throw InvalidInput("category dictionary: the views have no features");
    if (!data.allFinite()) throw InvalidInput("category dictionary: a feature is not finite");
    const int k = static_cast<int>(std::min<Eigen::Index>(params_.max_words, data.rows()));
    KMeansResult result = KMeans(data, LloydParams(params_, k, rng_.Next()));
    counts_ = ClusterSizes(result.assignment, k);
    words_ = std::move(result.centres);
}

void IncrementalKMeans::OwnWords() {
    if (view_ == nullptr) return;
    words_ = words();
    view_ = nullptr;
    view_rows_ = 0;
    view_cols_ = 0;
    view_owner_.reset();
}

void IncrementalKMeans::Update(std::span<const FeatureMatrix> earlier,
                               std::span<const FeatureMatrix> added) {
    OwnWords();
    if (empty()) {
        const FeatureMatrix data = Stack(earlier, added, -1);
        if (data.rows() == 0) return;
        const FeatureMatrix* one = &data;
        Create(std::span<const FeatureMatrix>(one, 1));
        return;
    }
    Eigen::Index added_rows = 0;
    for (const auto& view : added) added_rows += view.rows();
    if (added_rows == 0) return;
    switch (params_.rule) {
        case UpdateRule::kRecluster:
            Recluster(earlier, added);
            break;
        case UpdateRule::kSequential:
            Sequential(added);
            break;
        case UpdateRule::kSummary:
            Summary(added);
            break;
        case UpdateRule::kBounded:
            if (ReadsEarlier(added_rows)) {
                Recluster(earlier, added);
            } else {
                Summary(added);
            }
            break;
    }
}

std::int64_t IncrementalKMeans::Absorbed() const {
    std::int64_t total = 0;
    for (const std::int64_t count : counts_) total += count;
    return total;
}

bool IncrementalKMeans::ReadsEarlier(std::int64_t added_rows) const {
    if (empty()) return true;  // Update creates the dictionary from everything
    switch (params_.rule) {
        case UpdateRule::kRecluster:
            return true;
        case UpdateRule::kSequential:
        case UpdateRule::kSummary:
            return false;
        case UpdateRule::kBounded:
            return Absorbed() + added_rows <= params_.recluster_features;
    }
    return true;
}

void IncrementalKMeans::Recluster(std::span<const FeatureMatrix> earlier,
                                  std::span<const FeatureMatrix> added) {
    const FeatureMatrix data = Stack(earlier, added, words_.cols());
    if (!data.allFinite()) throw InvalidInput("category dictionary: a feature is not finite");
    if (data.rows() < words_.rows()) {
        throw InvalidInput("category dictionary: re-clustering " + std::to_string(data.rows()) +
                           " features into " + std::to_string(words_.rows()) +
                           " words (earlier views missing?)");
    }
    const auto target = std::min<Eigen::Index>(params_.max_words, data.rows());
    FeatureMatrix initial = words_;
    if (target > initial.rows()) {
        const FeatureMatrix grown =
            KMeansPlusPlus(data, initial, static_cast<int>(target - initial.rows()), rng_);
        FeatureMatrix both(target, initial.cols());
        both << initial, grown;
        initial = std::move(both);
    }
    KMeansResult result =
        Lloyd(data, std::move(initial), LloydParams(params_, static_cast<int>(target), 0));
    for (int r = 0; r < params_.restarts; ++r) {
        KMeansResult fresh =
            KMeans(data, LloydParams(params_, static_cast<int>(target), rng_.Next()));
        if (fresh.objective < result.objective) result = std::move(fresh);
    }
    counts_ = ClusterSizes(result.assignment, target);
    words_ = std::move(result.centres);
}

void IncrementalKMeans::Sequential(std::span<const FeatureMatrix> added) {
    const FeatureMatrix data = Stack(added, {}, words_.cols());
    if (!data.allFinite()) throw InvalidInput("category dictionary: a feature is not finite");
    for (Eigen::Index i = 0; i < data.rows(); ++i) {
        const auto x = data.row(i);
        if (words_.rows() < params_.max_words) {
            FeatureMatrix grown(words_.rows() + 1, words_.cols());
            grown << words_, x;
            words_ = std::move(grown);
            counts_.push_back(1);
            continue;
        }
        const Eigen::VectorXf d2 = (words_.rowwise() - x).rowwise().squaredNorm();
        Eigen::Index nearest = 0;
        for (Eigen::Index j = 1; j < d2.size(); ++j) {
            if (d2[j] < d2[nearest]) nearest = j;
        }
        auto& count = counts_[static_cast<std::size_t>(nearest)];
        ++count;
        words_.row(nearest) += (x - words_.row(nearest)) / static_cast<float>(count);
    }
}

void IncrementalKMeans::Summary(std::span<const FeatureMatrix> added) {
    const FeatureMatrix features = Stack(added, {}, words_.cols());
    if (!features.allFinite()) throw InvalidInput("category dictionary: a feature is not finite");
    const Eigen::Index old_words = words_.rows();
    // The summary: the words (weight: the features they stand for), then the new features.
    FeatureMatrix points(old_words + features.rows(), words_.cols());
    points << words_, features;
    std::vector<std::int64_t> weight(static_cast<std::size_t>(points.rows()), 1);
    for (Eigen::Index j = 0; j < old_words; ++j) {
        weight[static_cast<std::size_t>(j)] = counts_[static_cast<std::size_t>(j)];  // may be 0
    }
    FeatureMatrix centres = words_;
    const auto target = std::min<Eigen::Index>(params_.max_words, points.rows());
    if (target > old_words) {
        const FeatureMatrix grown =
            KMeansPlusPlus(features, words_, static_cast<int>(target - old_words), rng_);
        FeatureMatrix both(target, words_.cols());
        both << words_, grown;
        centres = std::move(both);
    }
    // Weighted Lloyd: assign; move each centre to the weighted mean of its points (a centre
    // left without points stays); stop when no centre moved by more than tolerance x the
    // largest centre's norm, or after max_iterations.
    const double scale = std::max(1e-30, static_cast<double>(centres.rowwise().norm().maxCoeff()));
    std::vector<int> assignment = NearestCentres(centres, points, params_.threads);
    for (int iteration = 0; iteration < params_.max_iterations; ++iteration) {
        Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(centres.rows(), centres.cols());
        std::vector<double> mass(static_cast<std::size_t>(centres.rows()), 0.0);
        for (Eigen::Index i = 0; i < points.rows(); ++i) {
            const auto j = assignment[static_cast<std::size_t>(i)];
            const auto w = static_cast<double>(weight[static_cast<std::size_t>(i)]);
            sums.row(j) += w * points.row(i).cast<double>();
            mass[static_cast<std::size_t>(j)] += w;
        }
        double moved = 0.0;
        for (Eigen::Index j = 0; j < centres.rows(); ++j) {
            const double m = mass[static_cast<std::size_t>(j)];
            if (m == 0.0) continue;
            const Eigen::RowVectorXf mean = (sums.row(j) / m).cast<float>();
            moved = std::max(moved, static_cast<double>((mean - centres.row(j)).norm()));
            centres.row(j) = mean;
        }
        assignment = NearestCentres(centres, points, params_.threads);
        if (moved <= params_.tolerance * scale) break;
    }
    counts_.assign(static_cast<std::size_t>(centres.rows()), 0);
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
        counts_[static_cast<std::size_t>(assignment[static_cast<std::size_t>(i)])] +=
            weight[static_cast<std::size_t>(i)];
    }
    words_ = std::move(centres);
}

void IncrementalKMeans::Save(ByteWriter& out) const {
    const bool bounded = params_.rule == UpdateRule::kBounded;
    out.Header(kTag, bounded ? kVersion : 1);
    out.Put<std::int32_t>(params_.max_words);
    out.Put<std::int32_t>(static_cast<std::int32_t>(params_.rule));  // 0-3: the enum's order
    out.Put<std::int32_t>(params_.max_iterations);
    out.Put<double>(params_.tolerance);
    out.Put<std::uint64_t>(params_.seed);
    out.Put<std::int32_t>(params_.threads);
    out.Put<std::int32_t>(params_.restarts);
    if (bounded) out.Put<std::int64_t>(params_.recluster_features);
    if (view_ != nullptr) {
        // The words where Load found them: held, not copied (ByteWriter::PutShared).
        out.Put<std::uint64_t>(static_cast<std::uint64_t>(view_rows_));
        out.Put<std::uint64_t>(static_cast<std::uint64_t>(view_cols_));
        out.PutShared({reinterpret_cast<const std::uint8_t*>(view_),
                       static_cast<std::size_t>(view_rows_ * view_cols_) * sizeof(float)},
                      view_owner_);
    } else {
        out.PutMatrix(words());
    }
    out.PutArray<std::int64_t>(counts_);
    const auto state = rng_.State();
    out.PutArray<std::uint64_t>(state);
}

IncrementalKMeans IncrementalKMeans::Load(ByteReader& in) {
    const std::uint32_t version = in.ExpectHeader(kTag, kVersion);
    IncrementalKMeansParams params;
    params.max_words = in.Get<std::int32_t>();
    const auto rule = in.Get<std::int32_t>();
    if (rule < 0 || rule > 3) in.Fail("category dictionary: unknown update rule");
    if ((rule == 3) != (version == 2)) {
        in.Fail("category dictionary: update rule " + std::to_string(rule) + " in version " +
                std::to_string(version));
    }
    params.rule = static_cast<UpdateRule>(rule);
    params.max_iterations = in.Get<std::int32_t>();
    params.tolerance = in.Get<double>();
    params.seed = in.Get<std::uint64_t>();
    params.threads = in.Get<std::int32_t>();
    params.restarts = in.Get<std::int32_t>();
    if (version == 2) params.recluster_features = in.Get<std::int64_t>();
    try {
        params.Validate();
    } catch (const InvalidArgument& error) {
        in.Fail(error.what());
    }
    IncrementalKMeans dictionary(params);
    Eigen::Index rows = 0;
    Eigen::Index cols = 0;
    const std::uint8_t* floats = in.TakeMatrix(rows, cols);
    if (rows * cols > 0 && in.owner() &&
        reinterpret_cast<std::uintptr_t>(floats) % alignof(float) == 0) {
        dictionary.view_ = reinterpret_cast<const float*>(floats);
        dictionary.view_rows_ = rows;
        dictionary.view_cols_ = cols;
        dictionary.view_owner_ = in.owner();
    } else {
        dictionary.words_.resize(rows, cols);
        if (rows * cols > 0) {
            std::memcpy(dictionary.words_.data(), floats,
                        static_cast<std::size_t>(rows * cols) * sizeof(float));
        }
    }
    dictionary.counts_ = in.GetArray<std::int64_t>();
    const auto state = in.GetArray<std::uint64_t>();
    if (state.size() != 4) in.Fail("category dictionary: generator state is not 4 words");
    if (static_cast<Eigen::Index>(dictionary.counts_.size()) != rows) {
        in.Fail("category dictionary: counts and words disagree");
    }
    if (rows > params.max_words) in.Fail("category dictionary: more words than max_words");
    if (!dictionary.words().allFinite()) in.Fail("category dictionary: a word is not finite");
    dictionary.rng_.SetState({state[0], state[1], state[2], state[3]});
    return dictionary;
}

}  // namespace oe3d::dictionary
