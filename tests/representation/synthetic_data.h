// Synthetic spin images for the representation and learning tests: each category draws its
// rows from its own few prototype patterns (plus noise), normalised like spin images, so two
// categories are clearly different and every method should tell them apart.
#pragma once

#include <vector>

#include "oe3d/core/random.h"
#include "oe3d/core/types.h"
#include "oe3d/features/features.h"

namespace oe3d::testing {

inline constexpr int kSyntheticBins = 45;  // IW = 4: (4 + 1) x (2 * 4 + 1)

class SyntheticCategories {
  public:
    // `categories` categories of `patterns` prototypes each.
    SyntheticCategories(int categories, int patterns, std::uint64_t seed) : rng_(seed) {
        for (int c = 0; c < categories; ++c) {
            FeatureMatrix prototypes(patterns, kSyntheticBins);
            for (int p = 0; p < patterns; ++p) {
                for (int b = 0; b < kSyntheticBins; ++b) {
                    // Sparse non-negative patterns: about a third of the bins are on.
                    prototypes(p, b) =
                        rng_.Uniform() < 0.33 ? static_cast<float>(rng_.Uniform()) : 0.0f;
                }
            }
            prototypes_.push_back(prototypes);
        }
    }

    // One view of category c: `rows` spin images. Dim: (rows, kSyntheticBins).
    FeatureMatrix View(int category, int rows) {
        const FeatureMatrix& prototypes = prototypes_[category];
        FeatureMatrix view(rows, kSyntheticBins);
        for (int r = 0; r < rows; ++r) {
            const auto p = static_cast<Eigen::Index>(rng_.Below(prototypes.rows()));
            float sum = 0.0f;
            for (int b = 0; b < kSyntheticBins; ++b) {
                const float noise = 0.05f * static_cast<float>(rng_.Uniform());
                view(r, b) = prototypes(p, b) + noise;
                sum += view(r, b);
            }
            view.row(r) /= sum;
        }
        return view;
    }

    std::vector<FeatureMatrix> Views(int category, int count, int rows) {
        std::vector<FeatureMatrix> views;
        for (int v = 0; v < count; ++v) views.push_back(View(category, rows));
        return views;
    }

    // A pool with `views_per_category` views of every category, stacked. Dim: (n, bins).
    FeatureMatrix Pool(int views_per_category, int rows) {
        const int categories = static_cast<int>(prototypes_.size());
        FeatureMatrix pool(categories * views_per_category * rows, kSyntheticBins);
        int at = 0;
        for (int c = 0; c < categories; ++c) {
            for (int v = 0; v < views_per_category; ++v) {
                pool.middleRows(at, rows) = View(c, rows);
                at += rows;
            }
        }
        return pool;
    }

  private:
    Rng rng_;
    std::vector<FeatureMatrix> prototypes_;
};

// A stand-in for a view's 640-bin ESF histogram (the esf method's input), made from its spin
// images so that it is as category-dependent as they are: the mean spin image tiled over the
// bins, plus a floor, normalised; flat for a view without spin images.
inline Vector SyntheticEsf(const FeatureMatrix& spin_images) {
    constexpr int kBins = 640;
    Vector esf = Vector::Constant(kBins, 1e-3f);
    if (spin_images.rows() > 0 && spin_images.cols() > 0) {
        const Vector mean = spin_images.colwise().mean().transpose();
        for (int b = 0; b < kBins; ++b) esf[b] += mean[b % mean.size()];
    }
    return esf / esf.sum();
}

// A stand-in for a view's radius (ViewFeatures::radius), 5-15 cm, as category-dependent as
// the spin images: 5 cm + 10 cm x the first bin of the mean spin image.
inline float SyntheticRadius(const FeatureMatrix& spin_images) {
    if (spin_images.rows() == 0 || spin_images.cols() == 0) return 0.1f;
    return 0.05f + 0.1f * spin_images.col(0).mean();
}

// The features of a view that has spin images (Dim: (rows, bins)), their SyntheticEsf and
// SyntheticRadius.
inline features::ViewFeatures AsView(FeatureMatrix spin_images) {
    features::ViewFeatures view;
    view.esf = SyntheticEsf(spin_images);
    view.radius = SyntheticRadius(spin_images);
    view.spin_images = std::move(spin_images);
    return view;
}

inline std::vector<features::ViewFeatures> AsViews(std::vector<FeatureMatrix> spin_images) {
    std::vector<features::ViewFeatures> views;
    for (auto& spins : spin_images) views.push_back(AsView(std::move(spins)));
    return views;
}

}  // namespace oe3d::testing
