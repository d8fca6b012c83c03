// race (Oliveira et al. 2016) as the paper's reference code compares objects: an object is the
// set of its spin images, and the distance from a target t to a stored object O is
//   D(t, O) = (1/|t|) sum over t's spin images of min over O's spin images of |s_t - s_O|^2.
// It learns nothing beyond the stored spin images, so it cannot recognize without them.
#include <algorithm>
#include <limits>
#include <string>

#include "methods.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"

namespace oe3d::representation::detail {
namespace {

constexpr std::uint32_t kRaceVersion = 1;

class Race final : public Method {
  public:
    explicit Race(const MethodParams& params) : Method(params) {}

  private:
    void Learn(int category, std::span<const features::ViewFeatures> views) override {
        bins_ = CheckSpinImages(name(), views, bins_);
        if (category == NumCategories()) norms_.emplace_back();
        for (const auto& view : views) {
            norms_[category].push_back(view.spin_images.rowwise().squaredNorm());
        }
    }

    void Unlearn(int category) override { norms_.erase(norms_.begin() + category); }
    // A category's spin images are all that its instances' distances read.
    bool LearnsLocally() const override { return true; }

    std::vector<std::vector<double>> Compare(const features::ViewFeatures& view) const override {
        const FeatureMatrix& target = view.spin_images;
        CheckTarget(name(), view, bins_ > 0 ? bins_ : -1);
        const auto& objects = instances();
        std::vector<std::vector<double>> result(objects.size());
        std::vector<std::pair<int, int>> flat;
        for (std::size_t c = 0; c < objects.size(); ++c) {
            result[c].assign(objects[c].size(), 0.0);
            for (std::size_t i = 0; i < objects[c].size(); ++i) {
                flat.emplace_back(static_cast<int>(c), static_cast<int>(i));
            }
        }
        const Vector target_norms = target.rowwise().squaredNorm();
        ParallelFor(flat.size(), Threads(), [&](std::size_t f) {
            const auto [c, i] = flat[f];
            result[c][i] =
                SetDistance(target, target_norms, objects[c][i].spin_images, norms_[c][i]);
        });
        return result;
    }

    void SaveState(ByteWriter& out) const override {
        out.Header("RACE", kRaceVersion);
        out.Put<std::int32_t>(bins_);
    }

    void LoadState(ByteReader& in) override {
        in.ExpectHeader("RACE", kRaceVersion);
        const int bins = in.Get<std::int32_t>();
        norms_.clear();
        bins_ = bins;
        for (const auto& category : instances()) {
            if (category.empty()) in.Fail("a category without instances");
            bins_ = CheckSpinImages(name(), category, bins_);
            norms_.emplace_back();
            for (const auto& view : category) {
                norms_.back().push_back(view.spin_images.rowwise().squaredNorm());
            }
        }
        bins_ = bins;
    }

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

    int bins_ = 0;
    std::vector<std::vector<Vector>> norms_;  // norms_[c][i] Dim: (keypoints)
};

}  // namespace

std::unique_ptr<Method> CreateRace(const MethodParams& params, const FeatureMatrix* /*pool*/) {
    return std::make_unique<Race>(params);
}

}  // namespace oe3d::representation::detail
