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
//
// Two passes: the bins and weights of every support point first (no dependence between points,
// so the compiler vectorises it: the same IEEE operations per point, hence the same values),
// then the additions into the image in support order, as one loop would do them.
// The bin (alpha_bin * columns + beta_bin) and weights (a, b) of one point inside the
// cylinder, computed alone, with PCL's handling of the far border (alpha_bin == width or
// beta_bin == 2 width: into the last bin). AccumulateSpinImage's vector pass gives the same
// values for every other point and leaves the border points to this.
int BorderBin(const Eigen::Vector3f& point, const Eigen::Vector3f& origin,
              const Eigen::Vector3f& axis, const SpinImageParams& params, double& a, double& b) {
    const int width = params.image_width;
    const int columns = 2 * width + 1;
    const double bin_size = static_cast<double>(params.support_length) / width / std::sqrt(2.0);
    const Eigen::Vector3f direction = point - origin;
    const double direction_norm = std::sqrt(Dot(direction, direction));
    double cos_dir_axis = static_cast<double>(Dot(direction, axis)) / direction_norm;
    cos_dir_axis = std::max(-1.0, std::min(1.0, cos_dir_axis));  // NaN becomes 1
    double beta = direction_norm * cos_dir_axis;
    double alpha = direction_norm * std::sqrt(1.0 - cos_dir_axis * cos_dir_axis);
    int beta_bin = static_cast<int>(std::floor(beta / bin_size)) + width;
    int alpha_bin = static_cast<int>(std::floor(alpha / bin_size));
    if (alpha_bin == width) {
        --alpha_bin;
        alpha = bin_size * (alpha_bin + 1) - std::numeric_limits<double>::epsilon();
    }
    if (beta_bin == 2 * width) {
        --beta_bin;
        beta = bin_size * (beta_bin - width + 1) - std::numeric_limits<double>::epsilon();
    }
    a = alpha / bin_size - alpha_bin;
    b = beta / bin_size - (beta_bin - width);
    return alpha_bin * columns + beta_bin;
}

struct SpinScratch {
    std::vector<float> x, y, z;  // the support points, by coordinate
    std::vector<int> offset;     // bin of the point's corner; -1 outside, -2 on the border
    std::vector<double> a, b;    // its bilinear weights
};

void AccumulateSpinImage(std::span<const Eigen::Vector3f> points,
                         std::span<const Eigen::Vector3f> normals, std::uint32_t keypoint,
                         std::span<const std::uint32_t> support, const SpinImageParams& params,
                         std::span<double> image, SpinScratch& scratch) {
    const int width = params.image_width;
    const int columns = 2 * width + 1;
    const double bin_size = static_cast<double>(params.support_length) / width / std::sqrt(2.0);
    const double limit = bin_size * width;
    const double support_angle_cos = params.support_angle_cos;
    const Eigen::Vector3f origin = points[keypoint];
    const Eigen::Vector3f axis = normals[keypoint];
    const std::size_t n = support.size();

    scratch.x.resize(n);
    scratch.y.resize(n);
    scratch.z.resize(n);
    scratch.offset.resize(n);
    scratch.a.resize(n);
    scratch.b.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3f& q = points[support[i]];
        scratch.x[i] = q.x();
        scratch.y[i] = q.y();
        scratch.z[i] = q.z();
    }
    const float ox = origin.x(), oy = origin.y(), oz = origin.z();
    const float ax = axis.x(), ay = axis.y(), az = axis.z();
    const float* __restrict px = scratch.x.data();
    const float* __restrict py = scratch.y.data();
    const float* __restrict pz = scratch.z.data();
    int* __restrict offsets = scratch.offset.data();
    double* __restrict as = scratch.a.data();
    double* __restrict bs = scratch.b.data();
    constexpr double kTiny = 10 * std::numeric_limits<double>::epsilon();
    for (std::size_t i = 0; i < n; ++i) {
        // direction = q - origin; Dot(direction, direction), Dot(direction, axis) in float.
        const float dx = px[i] - ox;
        const float dy = py[i] - oy;
        const float dz = pz[i] - oz;
        const double direction_norm = std::sqrt(dx * dx + dy * dy + dz * dz);  // float sqrt
        const double along = dx * ax + dy * ay + dz * az;
        double cos_dir_axis = along / direction_norm;
        // std::max(-1.0, std::min(1.0, c)): NaN becomes 1.
        cos_dir_axis = cos_dir_axis < 1.0 ? cos_dir_axis : 1.0;
        cos_dir_axis = -1.0 < cos_dir_axis ? cos_dir_axis : -1.0;
        double beta = direction_norm * cos_dir_axis;
        double alpha = direction_norm * std::sqrt(1.0 - cos_dir_axis * cos_dir_axis);
        // Branch-free (non-short-circuit &, selects), so that the loop vectorises.
        const bool inside =
            !(direction_norm < kTiny) & !(std::abs(beta) >= limit) & !(alpha >= limit);
        const double beta_bins = beta / bin_size;
        const double alpha_bins = alpha / bin_size;
        // Inside the cylinder both floors are in [-width, width]; elsewhere they are taken at
        // 0 so that the conversions to int stay defined.
        const int beta_bin = static_cast<int>(std::floor(inside ? beta_bins : 0.0)) + width;
        const int alpha_bin = static_cast<int>(std::floor(inside ? alpha_bins : 0.0));
        as[i] = alpha_bins - alpha_bin;
        bs[i] = beta_bins - (beta_bin - width);
        // A point on the cylinder's far border (alpha_bin == width or beta_bin == 2 width, rare)
        // is moved into the last bin by the second pass, as PCL does.
        const bool border = (alpha_bin == width) | (beta_bin == 2 * width);
        offsets[i] = inside ? (border ? -2 : alpha_bin * columns + beta_bin) : -1;
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (offsets[i] == -1) continue;
        if (support_angle_cos > 0.0) {
            double cos_normals = Dot(axis, normals[support[i]]);
            cos_normals = std::max(-1.0, std::min(1.0, cos_normals));  // NaN becomes 1
            if (std::abs(cos_normals) < support_angle_cos) continue;
        }
        double a = as[i];
        double b = bs[i];
        int offset = offsets[i];
        if (offset == -2) offset = BorderBin(points[support[i]], origin, axis, params, a, b);
        double* row = image.data() + offset;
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
        SpinScratch scratch;
        const std::size_t begin = keypoints.size() * chunk / chunks;
        const std::size_t end = keypoints.size() * (chunk + 1) / chunks;
        for (std::size_t k = begin; k < end; ++k) {
            index.RadiusSearch(points[keypoints[k]], params.support_length, support);
            std::fill(image.begin(), image.end(), 0.0);
            AccumulateSpinImage(points, normals, keypoints[k], support, params, image, scratch);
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
