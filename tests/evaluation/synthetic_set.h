// A small labelled set of synthetic views for the evaluation tests: `categories` categories x
// `instances` physical objects x `views` views each, every view `keypoints` spin images drawn
// around prototypes of its category (three per category, seeded), so that every method can
// tell the categories apart and a run takes milliseconds.
#pragma once

#include <atomic>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "oe3d/core/random.h"
#include "oe3d/evaluation/feature_source.h"
#include "oe3d/evaluation/labelled_set.h"
#include "oe3d/features/features.h"
#include "oe3d/learning/agent.h"

namespace oe3d::evaluation::testing {

struct SyntheticSet {
    LabelledSet set;
    std::vector<features::ViewFeatures> features;
};

inline SyntheticSet MakeSyntheticSet(int categories, int instances, int views, int keypoints = 24,
                                     std::uint64_t seed = 7) {
    const int bins = features::FeatureParams{}.Bins();
    Rng rng(seed);
    SyntheticSet out;
    // Names built by appending (GCC 12 -O3 warns falsely on "c" + std::to_string(c)).
    const auto name = [](int c, int i) {
        std::string text = std::to_string(c);
        text.insert(text.begin(), 'c');
        if (i >= 0) text.append("_").append(std::to_string(i));
        return text;
    };
    for (int c = 0; c < categories; ++c) out.set.category_names.push_back(name(c, -1));
    for (int c = 0; c < categories; ++c) {
        // Three prototypes per category, each with mass on a few bins of its own.
        std::vector<FeatureMatrix> prototypes;
        for (int p = 0; p < 3; ++p) {
            FeatureMatrix proto = FeatureMatrix::Constant(1, bins, 0.01f);
            for (int b = 0; b < 6; ++b) {
                proto(0, static_cast<Eigen::Index>(rng.Below(static_cast<std::uint64_t>(bins)))) +=
                    1.0f;
            }
            prototypes.push_back(proto / proto.sum());
        }
        for (int i = 0; i < instances; ++i) {
            const int instance = static_cast<int>(out.set.instance_names.size());
            out.set.instance_names.push_back(name(c, i));
            for (int v = 0; v < views; ++v) {
                features::ViewFeatures view;
                view.keypoints = FeatureMatrix(keypoints, 3);
                view.spin_images = FeatureMatrix(keypoints, bins);
                for (int k = 0; k < keypoints; ++k) {
                    for (int d = 0; d < 3; ++d) {
                        view.keypoints(k, d) = static_cast<float>(rng.Uniform());
                    }
                    const auto& proto = prototypes[rng.Below(prototypes.size())];
                    for (int b = 0; b < bins; ++b) {
                        view.spin_images(k, b) =
                            proto(0, b) * static_cast<float>(0.5 + rng.Uniform());
                    }
                    view.spin_images.row(k) /= view.spin_images.row(k).sum();
                }
                out.set.category.push_back(c);
                out.set.instance.push_back(instance);
                out.features.push_back(std::move(view));
            }
        }
    }
    return out;
}

// The set's features behind the feature cache in `dir`, as the command line reads them: a file
// per view (its index as text) whose pipeline gives the view's synthetic features.
inline std::unique_ptr<CachedFeatureSource> CachedSource(const SyntheticSet& data,
                                                         const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> files;
    for (std::size_t v = 0; v < data.features.size(); ++v) {
        files.push_back(dir / (std::to_string(v) + ".view"));
        std::ofstream(files.back()) << v;
    }
    const auto* features = &data.features;
    return std::make_unique<CachedFeatureSource>(
        files, features::FeatureParams{}, dir / "cache", 2,
        [features](const std::filesystem::path& file) {
            return (*features)[std::stoul(file.stem().string())];
        });
}

// A source that counts the views read from it.
class CountingSource final : public FeatureSource {
  public:
    explicit CountingSource(const FeatureSource& inner) : inner_(inner) {}
    std::size_t size() const override { return inner_.size(); }
    features::ViewFeatures Get(std::size_t view) const override {
        ++reads_;
        return inner_.Get(view);
    }
    std::size_t SpinImageRows(std::size_t view) const override {
        return inner_.SpinImageRows(view);
    }
    int reads() const { return reads_.load(); }

  private:
    const FeatureSource& inner_;
    mutable std::atomic<int> reads_{0};
};

// Small, fast agent parameters for `method` (tiny dictionaries and topic models).
inline learning::AgentParams SmallParams(const std::string& method) {
    learning::AgentParams params;
    params.method.method = method;
    params.method.shared_words = 12;
    params.method.topics = 6;
    params.method.specific_words = 6;
    params.method.gibbs_iterations = 5;
    return params;
}

}  // namespace oe3d::evaluation::testing
