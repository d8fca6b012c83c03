#include "oe3d/features/spin_image.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "oe3d/core/parallel.h"

namespace oe3d::features {
namespace {

// Float dot product in Eigen's (and so PCL's) order of operations.
float Dot(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return a.x() * b.x() + a.y() * b.y() + a.z() * b.z();
}

// Accumulates the spin image of points[keypoint] into `image` (Dim: (IW + 1, 2 IW + 1),
// row-major, zeroed by the caller), over the candidate points `support`.
// The arithmetic follows pcl::SpinImageEstimation::computeSiForPoint step by step (float
// direction and norm, double cylinder coordinates) so that bins match PCL's to rounding.
void AccumulateSpinImage(std::span<const Eigen::Vector3f> points,
                         std::span<const Eigen::Vector3f> normals, std::uint32_t keypoint,
                         std::span<const std::uint32_t> support, const SpinImageParams& params,
                         std::span<double> image) {
    const int width = params.image_width;
    const int columns = 2 * width + 1;
    const double bin_size = static_cast<double>(params.support_length) / width / std::sqrt(2.0);
    const double limit = bin_size * width;
    const double support_angle_cos = params.support_angle_cos;
    const Eigen::Vector3f origin = points[keypoint];
    const Eigen::Vector3f axis = normals[keypoint];

    for (const std::uint32_t j : support) {
        if (support_angle_cos > 0.0) {
            double cos_normals = Dot(axis, normals[j]);
            cos_normals = std::max(-1.0, std::min(1.0, cos_normals));  // NaN becomes 1
            if (std::abs(cos_normals) < support_angle_cos) continue;
        }
        const Eigen::Vector3f direction = points[j] - origin;
        const double direction_norm = std::sqrt(Dot(direction, direction));
        if (direction_norm < 10 * std::numeric_limits<double>::epsilon()) continue;

        double cos_dir_axis = static_cast<double>(Dot(direction, axis)) / direction_norm;
        cos_dir_axis = std::max(-1.0, std::min(1.0, cos_dir_axis));  // NaN becomes 1
        double beta = direction_norm * cos_dir_axis;
        double alpha = direction_norm * std::sqrt(1.0 - cos_dir_axis * cos_dir_axis);
        if (std::abs(beta) >= limit || alpha >= limit) continue;  // outside the cylinder

        int beta_bin = static_cast<int>(std::floor(beta / bin_size)) + width;
        int alpha_bin = static_cast<int>(std::floor(alpha / bin_size));
        if (alpha_bin == width) {  // on the border: into the last bin, as PCL does
            --alpha_bin;
            alpha = bin_size * (alpha_bin + 1) - std::numeric_limits<double>::epsilon();
        }
        if (beta_bin == 2 * width) {
            --beta_bin;
            beta = bin_size * (beta_bin - width + 1) - std::numeric_limits<double>::epsilon();
        }
        const double a = alpha / bin_size - alpha_bin;
        const double b = beta / bin_size - (beta_bin - width);
        double* row = image.data() + static_cast<std::ptrdiff_t>(alpha_bin) * columns + beta_bin;
        row[0] += (1 - a) * (1 - b);
        row[1] += (1 - a) * b;
        row[columns] += a * (1 - b);
        row[columns + 1] += a * b;
    }
}

}  // namespace

FeatureMatrix SpinImages(std::span<const Eigen::Vector3f> points,
                         std::span<const Eigen::Vector3f> normals, const PointIndex& index,
                         std::span<const std::uint32_t> keypoints, const SpinImageParams& params,
                         int threads) {
    const int bins = params.Bins();
    FeatureMatrix images = FeatureMatrix::Zero(static_cast<Eigen::Index>(keypoints.size()), bins);
    const int workers = ResolveThreads(threads);
    const std::size_t chunks =
        std::min<std::size_t>(keypoints.size(), static_cast<std::size_t>(workers) * 4);
    ParallelForDynamic(chunks, workers, [&](std::size_t chunk) {
        std::vector<std::uint32_t> support;
        std::vector<double> image(static_cast<std::size_t>(bins));
        const std::size_t begin = keypoints.size() * chunk / chunks;
        const std::size_t end = keypoints.size() * (chunk + 1) / chunks;
        for (std::size_t k = begin; k < end; ++k) {
            index.RadiusSearch(points[keypoints[k]], params.support_length, support);
            std::fill(image.begin(), image.end(), 0.0);
            AccumulateSpinImage(points, normals, keypoints[k], support, params, image);
            double total = 0.0;
            for (const double v : image) total += v;
            if (total <= 0.0) continue;  // nothing in the cylinder: all zeros
            for (int i = 0; i < bins; ++i) {
                images(static_cast<Eigen::Index>(k), i) = static_cast<float>(image[i] / total);
            }
        }
    });
    return images;
}

}  // namespace oe3d::features
