// RACE (Oliveira et al. 2016) as the paper's reference code compares objects: an object is the
// set of its spin images, and the distance from a target t to a stored object O is
//   D(t, O) = (1/|t|) sum over t's spin images of min over O's spin images of |s_t - s_O|^2.
#include <algorithm>
#include <limits>
#include <string>

#include "methods.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"

namespace oe3d::representation {
namespace detail {

int CheckViews(std::string_view method, int category, int num_categories,
               std::span<const FeatureMatrix> views, int bins) {
    const std::string name(method);
    if (category < 0 || category > num_categories) {
        throw InvalidArgument("method " + name + ": category " + std::to_string(category) +
                              " out of range 0.." + std::to_string(num_categories));
    }
    if (views.empty()) throw InvalidArgument("method " + name + ": no views to add");
    int width = bins;
    for (const auto& view : views) {
        if (width <= 0) width = static_cast<int>(view.cols());
        if (view.cols() != width) {
            throw InvalidInput("method " + name + ": a view has " + std::to_string(view.cols()) +
                               " bins per spin image, expected " + std::to_string(width));
        }
        if (!view.allFinite()) throw InvalidInput("method " + name + ": a view is not finite");
    }
    return width;
}

void CheckCategory(std::string_view method, int category, int num_categories) {
    if (category < 0 || category >= num_categories) {
        throw InvalidArgument("method " + std::string(method) + ": category " +
                              std::to_string(category) + " out of range 0.." +
                              std::to_string(num_categories - 1));
    }
}

namespace {

constexpr std::uint32_t kRaceVersion = 1;

class Race final : public Method {
  public:
    explicit Race(const MethodParams& params) : params_(params) {}

    std::string_view name() const override { return "race"; }

    void AddInstances(int category, std::span<const FeatureMatrix> views) override {
        bins_ = CheckViews(name(), category, NumCategories(), views, bins_);
        if (category == NumCategories()) {
            instances_.emplace_back();
            norms_.emplace_back();
        }
        for (const auto& view : views) {
            instances_[category].push_back(view);
            norms_[category].push_back(view.rowwise().squaredNorm());
        }
    }

    void RemoveCategory(int category) override {
        CheckCategory(name(), category, NumCategories());
        instances_.erase(instances_.begin() + category);
        norms_.erase(norms_.begin() + category);
    }

    void UpdateTopics() override {}

    int NumCategories() const override { return static_cast<int>(instances_.size()); }
    int NumInstances(int category) const override {
        CheckCategory(name(), category, NumCategories());
        return static_cast<int>(instances_[category].size());
    }
    const FeatureMatrix& InstanceFeatures(int category, int instance) const override {
        CheckCategory(name(), category, NumCategories());
        if (instance < 0 || instance >= NumInstances(category)) {
            throw InvalidArgument("method race: instance " + std::to_string(instance) +
                                  " out of range");
        }
        return instances_[category][instance];
    }

    std::vector<std::vector<double>> Distances(const FeatureMatrix& target) const override {
        if (bins_ > 0 && target.rows() > 0 && target.cols() != bins_) {
            throw InvalidInput("method race: target has " + std::to_string(target.cols()) +
                               " bins per spin image, expected " + std::to_string(bins_));
        }
        std::vector<std::vector<double>> result(instances_.size());
        std::vector<std::pair<int, int>> flat;
        for (std::size_t c = 0; c < instances_.size(); ++c) {
            result[c].assign(instances_[c].size(), 0.0);
            for (std::size_t i = 0; i < instances_[c].size(); ++i) {
                flat.emplace_back(static_cast<int>(c), static_cast<int>(i));
            }
        }
        const Vector target_norms = target.rowwise().squaredNorm();
        ParallelFor(flat.size(), params_.threads, [&](std::size_t f) {
            const auto [c, i] = flat[f];
            result[c][i] = SetDistance(target, target_norms, instances_[c][i], norms_[c][i]);
        });
        return result;
    }

    void Save(ByteWriter& out) const override {
        out.Header("RACE", kRaceVersion);
        out.Put<std::int32_t>(bins_);
    }

    void Load(ByteReader& in, std::vector<std::vector<FeatureMatrix>> instances) override {
        in.ExpectHeader("RACE", kRaceVersion);
        const int bins = in.Get<std::int32_t>();
        instances_.clear();
        norms_.clear();
        bins_ = bins;
        for (auto& category : instances) {
            if (category.empty()) in.Fail("a category without instances");
            AddInstances(NumCategories(), category);
        }
        bins_ = bins;
    }

  private:
    // Dim: target (n, bins), object (m, bins); norms are their rows' squared norms.
    static double SetDistance(const FeatureMatrix& target, const Vector& target_norms,
                              const FeatureMatrix& object, const Vector& object_norms) {
        if (target.rows() == 0) return 0.0;
        if (object.rows() == 0) return std::numeric_limits<double>::infinity();
        // |a - b|^2 = |a|^2 + |b|^2 - 2 a.b, with the cross terms as one matrix product.
        // Dim: (n, m)
        const Eigen::MatrixXf cross = target * object.transpose();
        double sum = 0.0;
        for (Eigen::Index r = 0; r < target.rows(); ++r) {
            float best = std::numeric_limits<float>::infinity();
            for (Eigen::Index o = 0; o < object.rows(); ++o) {
                best = std::min(best, object_norms[o] - 2.0f * cross(r, o));
            }
            sum += std::max(0.0f, best + target_norms[r]);
        }
        return sum / static_cast<double>(target.rows());
    }

    MethodParams params_;
    int bins_ = 0;
    // instances_[c][i] Dim: (keypoints, bins); norms_[c][i] Dim: (keypoints).
    std::vector<std::vector<FeatureMatrix>> instances_;
    std::vector<std::vector<Vector>> norms_;
};

}  // namespace

std::unique_ptr<Method> CreateRace(const MethodParams& params) {
    return std::make_unique<Race>(params);
}

}  // namespace detail
}  // namespace oe3d::representation
