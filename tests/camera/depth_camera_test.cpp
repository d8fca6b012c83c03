#include "oe3d/camera/depth_camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/features/features.h"
#include "oe3d/io/pcd.h"
#include "test_data.h"
#include "test_meshes.h"

namespace oe3d::camera {
namespace {

using testing::AddQuad;
using testing::Box;
using testing::IcoSphere;

constexpr double kFocal = 570.3;

RenderParams Ideal() {
    RenderParams params;
    params.noise.enabled = false;
    return params;
}

// A horizontal square of side `side` centred over the origin at height z.
io::TriangleMesh FlatSquare(float side, float z) {
    io::TriangleMesh mesh;
    const float h = side / 2;
    AddQuad(mesh, {-h, -h, z}, {h, -h, z}, {h, h, z}, {-h, h, z});
    return mesh;
}

// A square of side 0.3 m centred at (0, 0, 0.5), tilted by `degrees` about the x axis: its
// normal is (0, -sin, cos).
io::TriangleMesh TiltedSquare(double degrees) {
    const float a = static_cast<float>(degrees * std::numbers::pi / 180.0);
    const Eigen::Vector3f c(0.0f, 0.0f, 0.5f);
    const Eigen::Vector3f x(0.15f, 0.0f, 0.0f);
    const Eigen::Vector3f y(0.0f, 0.15f * std::cos(a), 0.15f * std::sin(a));
    io::TriangleMesh mesh;
    AddQuad(mesh, c - x - y, c + x - y, c + x + y, c - x + y);
    return mesh;
}

Eigen::Vector3d TiltedNormal(double degrees) {
    const double a = degrees * std::numbers::pi / 180.0;
    return {0.0, -std::sin(a), std::cos(a)};
}

// The angle between the ray of pixel (col, row) and `normal` (both sides alike).
double RayAngle(const Viewpoint& viewpoint, const Intrinsics& in, int col, int row,
                const Eigen::Vector3d& normal) {
    const Eigen::Vector3d ray =
        CameraToWorld(viewpoint) * Eigen::Vector3d((col - in.cx) / in.fx, (row - in.cy) / in.fy, 1);
    return std::acos(std::min(1.0, std::abs(normal.dot(ray)) / ray.norm()));
}

std::set<int> Pixels(const io::PointCloud& cloud) {
    return {cloud.pixel.begin(), cloud.pixel.end()};
}

// ---- the renderer against geometry computed by hand (noise off) ----

// A camera 1 m above the top of a 10 cm cube resting on the table. Looking straight down, world
// +y is up in the image: camera x = world x, camera y = -world y. The top face (z = 0.1) is at
// depth 1: u = 320 + 570.3 x for x in [-0.05, 0.05] is [291.485, 348.515], so columns 292..348
// (and rows 212..268) have their centres on it; the sides are seen edge-on or from behind the
// top. Point (col, row) is ((col - 320) / 570.3, -(row - 240) / 570.3, 0.1).
TEST(DepthCamera, CubeFromAboveIsTheHandComputedTopFace) {
    const auto cube = Box({-0.05f, -0.05f, 0.0f}, {0.05f, 0.05f, 0.1f});
    const Viewpoint above{{0.0, 0.0, 1.1}, {0.0, 0.0, 0.0}};
    const io::PointCloud cloud = RenderView(cube, above, Ideal(), 1);
    ASSERT_EQ(cloud.size(), 57u * 57u);
    EXPECT_EQ(cloud.width, 57 * 57);
    EXPECT_EQ(cloud.height, 1);
    ASSERT_EQ(cloud.pixel.size(), cloud.size());
    ASSERT_EQ(cloud.image_coords.size(), cloud.size());
    ASSERT_EQ(cloud.colours.size(), cloud.size());
    EXPECT_TRUE(cloud.normals.empty());
    std::size_t i = 0;
    for (int row = 212; row <= 268; ++row) {
        for (int col = 292; col <= 348; ++col, ++i) {
            EXPECT_EQ(cloud.pixel[i], row * 640 + col);
            EXPECT_EQ(cloud.image_coords[i], Eigen::Vector2i(col, row));
            EXPECT_NEAR(cloud.points[i].x(), (col - 320) / kFocal, 1e-6);
            EXPECT_NEAR(cloud.points[i].y(), -(row - 240) / kFocal, 1e-6);
            EXPECT_NEAR(cloud.points[i].z(), 0.1, 1e-6);
            EXPECT_EQ(cloud.colours[i], (std::array<std::uint8_t, 3>{200, 30, 30}));
        }
    }
    EXPECT_TRUE(cloud.sensor_origin.isApprox(Eigen::Vector3f(0.0f, 0.0f, 1.1f)));
    Eigen::Matrix3f expected;
    expected << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // columns: right, down, forward
    EXPECT_TRUE(cloud.sensor_orientation.toRotationMatrix().isApprox(expected, 1e-6f));
}

// From the side, level with the cube's middle, 1 m from its front face (y = -0.05): the same
// 57 x 57 pixels, at x = (col - 320) / 570.3, z = 0.05 - (row - 240) / 570.3.
TEST(DepthCamera, CubeFromTheSideIsTheHandComputedFrontFace) {
    const auto cube = Box({-0.05f, -0.05f, 0.0f}, {0.05f, 0.05f, 0.1f});
    const Viewpoint side{{0.0, -1.05, 0.05}, {0.0, 0.0, 0.05}};
    const io::PointCloud cloud = RenderView(cube, side, Ideal(), 1);
    ASSERT_EQ(cloud.size(), 57u * 57u);
    std::size_t i = 0;
    for (int row = 212; row <= 268; ++row) {
        for (int col = 292; col <= 348; ++col, ++i) {
            EXPECT_EQ(cloud.pixel[i], row * 640 + col);
            EXPECT_NEAR(cloud.points[i].x(), (col - 320) / kFocal, 1e-6);
            EXPECT_NEAR(cloud.points[i].y(), -0.05, 1e-6);
            EXPECT_NEAR(cloud.points[i].z(), 0.05 - (row - 240) / kFocal, 1e-6);
            EXPECT_EQ(cloud.colours[i], (std::array<std::uint8_t, 3>{30, 30, 200}));
        }
    }
    EXPECT_TRUE(cloud.sensor_origin.isApprox(Eigen::Vector3f(0.0f, -1.05f, 0.05f)));
}

// A cube sunk halfway into the table, seen from 2 cm above the table: the table hides the
// rows whose ray meets the front face below z = 0: z = 0.02 - (row - 240) / 570.3 >= 0 for
// row <= 251; the face's top edge (z = 0.05) is row 223.
TEST(DepthCamera, TheTableHidesWhatIsBelowIt) {
    const auto cube = Box({-0.05f, -0.05f, -0.05f}, {0.05f, 0.05f, 0.05f});
    const Viewpoint low{{0.0, -1.05, 0.02}, {0.0, 0.0, 0.02}};
    const io::PointCloud cloud = RenderView(cube, low, Ideal(), 1);
    ASSERT_EQ(cloud.size(), 29u * 57u);
    std::size_t i = 0;
    for (int row = 223; row <= 251; ++row) {
        for (int col = 292; col <= 348; ++col, ++i) {
            EXPECT_EQ(cloud.pixel[i], row * 640 + col);
            EXPECT_NEAR(cloud.points[i].z(), 0.02 - (row - 240) / kFocal, 1e-6);
            EXPECT_GE(cloud.points[i].z(), 0.0f);
        }
    }
}

// Every pixel whose ray passes well inside the sphere (0.99 of the radius; the geodesic
// sphere's faces are within 0.1% of it) has a point: shared edges leave no cracks.
TEST(DepthCamera, AClosedMeshHasNoCracks) {
    const Eigen::Vector3f centre(0.0f, 0.0f, 0.1f);
    const auto sphere = IcoSphere(centre, 0.1f, 4);
    RenderParams params = Ideal();
    for (const Viewpoint& viewpoint : SampleViewpoints({}, centre.cast<double>(), 6, 3)) {
        const io::PointCloud cloud = RenderView(sphere, viewpoint, params, 1);
        const std::set<int> seen = Pixels(cloud);
        const Eigen::Matrix3d rotation = CameraToWorld(viewpoint);
        int inside = 0;
        for (int row = 0; row < 480; ++row) {
            for (int col = 0; col < 640; ++col) {
                const Eigen::Vector3d ray =
                    (rotation * Eigen::Vector3d((col - 320.0) / kFocal, (row - 240.0) / kFocal, 1))
                        .normalized();
                const Eigen::Vector3d to_centre = centre.cast<double>() - viewpoint.eye;
                const double miss = (to_centre - to_centre.dot(ray) * ray).norm();
                if (miss < 0.099) {
                    ++inside;
                    EXPECT_TRUE(seen.count(row * 640 + col)) << "crack at " << col << "," << row;
                }
            }
        }
        EXPECT_GT(inside, 2000);
    }
}

// Colours are sampled at the perspective-correct barycentric coordinates: a quad seen at a
// steep angle (its far edge twice as far as its near edge) with a texture whose texel i has
// red 4 i along the quad's length; each point's red is that of its own position along the quad
// to within one texel (screen-affine interpolation is off by about five in the middle).
TEST(DepthCamera, TexturesAreSampledPerspectiveCorrect) {
    io::TriangleMesh quad;
    quad.vertices = {
        {-0.1f, 0.0f, 0.1f}, {0.1f, 0.0f, 0.1f}, {0.1f, 0.4f, 0.1f}, {-0.1f, 0.4f, 0.1f}};
    quad.faces = {{0, 1, 2}, {0, 2, 3}};
    const Eigen::Vector2f uv0(0.0f, 0.5f);
    const Eigen::Vector2f uv1(1.0f, 0.5f);
    quad.face_uvs = {{uv0, uv0, uv1}, {uv0, uv1, uv1}};
    quad.face_textures = {0, 0};
    io::Texture texture;
    texture.name = "ramp";
    texture.width = 64;
    texture.height = 1;
    for (int i = 0; i < 64; ++i) {
        texture.rgb.insert(texture.rgb.end(), {static_cast<std::uint8_t>(4 * i), 0, 0});
    }
    quad.textures = {texture};
    const Viewpoint steep{{0.0, -0.2, 0.35}, {0.0, 0.2, 0.1}};
    const io::PointCloud cloud = RenderView(quad, steep, Ideal(), 1);
    ASSERT_GT(cloud.size(), 10000u);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const double along = cloud.points[i].y() / 0.4;
        const int texel = std::min(static_cast<int>(along * 64.0), 63);
        EXPECT_NEAR(cloud.colours[i][0], 4 * texel, 4) << "at y = " << cloud.points[i].y();
    }
}

TEST(DepthCamera, ColourOffGivesNoColours) {
    RenderParams params = Ideal();
    params.colour = false;
    const auto cube = Box({-0.05f, -0.05f, 0.0f}, {0.05f, 0.05f, 0.1f});
    const io::PointCloud cloud = RenderView(cube, {{0.0, -0.8, 0.5}, {0.0, 0.0, 0.05}}, params, 1);
    EXPECT_GT(cloud.size(), 1000u);
    EXPECT_TRUE(cloud.colours.empty());
}

// ---- the noise model ----

struct Spread {
    double mean = 0.0;
    double std = 0.0;
    std::size_t n = 0;
};

// The depths (height of the eye above each point: the camera looks straight down) of `views`
// renders of `mesh` from `eye_height` above the origin, seeds 1..views.
Spread DepthSpread(const io::TriangleMesh& mesh, double eye_height, const RenderParams& params,
                   int views, std::vector<double>* depths = nullptr) {
    const DepthCamera camera(mesh, params);
    double sum = 0.0;
    double squares = 0.0;
    std::size_t n = 0;
    for (int seed = 1; seed <= views; ++seed) {
        const io::PointCloud cloud = camera.Render({{0.0, 0.0, eye_height}, {0.0, 0.0, 0.0}},
                                                   static_cast<std::uint64_t>(seed));
        for (const auto& p : cloud.points) {
            const double depth = eye_height - static_cast<double>(p.z());
            sum += depth;
            squares += depth * depth;
            ++n;
            if (depths) depths->push_back(depth);
        }
    }
    const double mean = sum / static_cast<double>(n);
    return {mean, std::sqrt((squares - sum * mean) / static_cast<double>(n - 1)), n};
}

// A plane facing the camera at 1 m: the measured depth spreads by Nguyen et al.'s
// sigma_z(1 m) = 0.0012 + 0.0019 * 0.6^2 = 1.884 mm. 100 views of 3249 pixels give 3.2e5
// depths, so the sample std has a relative standard error of 1/sqrt(2n) = 0.12%; the
// quantisation step at 1 m is 2.92 mm, and with Sheppard's correction the quantised spread is
// sigma_z up to a periodic term of relative size exp(-2 pi^2 sigma^2 / q^2) < 0.2%. The rays
// are within 3 degrees of the normal, where the angle term is below 1e-6 of sigma_z. A 1%
// tolerance is 8 standard errors; leaving out the correction gives 2.06 mm (+9%).
TEST(NoiseModel, AxialSpreadAtOneMetreIsSigmaZ) {
    const RenderParams params;  // the default Kinect noise
    const double sigma = params.noise.AxialSigma(1.0, 0.0);
    EXPECT_NEAR(sigma, 0.0012 + 0.0019 * 0.36, 1e-15);
    const Spread spread = DepthSpread(FlatSquare(0.1f, 0.1f), 1.1, params, 100);
    EXPECT_GT(spread.n, 300000u);
    EXPECT_NEAR(spread.std, sigma, 0.01 * sigma);
    EXPECT_NEAR(spread.mean, 1.0, 2e-5);
}

// Without quantisation the Gaussian alone is sigma_z: at 2 m, 6.064 mm (plane 0.2 m wide).
TEST(NoiseModel, AxialSpreadWithoutQuantisationAtTwoMetresIsSigmaZ) {
    RenderParams params;
    params.noise.disparity_step = 0.0;
    const double sigma = params.noise.AxialSigma(2.0, 0.0);
    EXPECT_NEAR(sigma, 0.0012 + 0.0019 * 1.6 * 1.6, 1e-15);
    const Spread spread = DepthSpread(FlatSquare(0.2f, 0.1f), 2.1, params, 100);
    EXPECT_GT(spread.n, 300000u);
    EXPECT_NEAR(spread.std, sigma, 0.01 * sigma);
}

// Depth comes from disparities in 1/8 pixel: fx * baseline / (z * step) is an integer for every
// measured depth, and the depth step at 1 m is 1^2 * 0.125 / (570.3 * 0.075) = 2.92 mm.
TEST(NoiseModel, DepthsLieOnTheDisparityGrid) {
    const RenderParams params;
    EXPECT_NEAR(params.noise.DepthStep(1.0, kFocal), 0.125 / (kFocal * 0.075), 1e-15);
    EXPECT_NEAR(params.noise.DepthStep(5.0, kFocal), 0.0731, 1e-4);  // K&E: about 7 cm at 5 m
    std::vector<double> depths;
    DepthSpread(FlatSquare(0.1f, 0.1f), 1.1, params, 3, &depths);
    std::set<long> levels;
    for (const double depth : depths) {
        const double steps = kFocal * 0.075 / (depth * 0.125);
        ASSERT_NEAR(steps, std::round(steps), 2e-3) << "depth " << depth;
        levels.insert(std::lround(steps));
    }
    EXPECT_GE(levels.size(), 4u);  // +-2 sigma spans several steps
}

// The dropped share of returns of a plane at 1 m is the rule's mean probability over its
// pixels (binomial, 20 views, within 5 standard errors), zero up to 60 degrees and growing
// with the angle after. Lateral noise is off so that every view sees the same pixels.
TEST(NoiseModel, GrazingDropoutGrowsWithTheAngle) {
    RenderParams params;
    params.noise.lateral_base = 0.0;
    params.noise.lateral_angle = 0.0;
    const Viewpoint above{{0.0, 0.0, 1.5}, {0.0, 0.0, 0.0}};
    double previous = -1.0;
    for (const double degrees : {0.0, 40.0, 65.0, 70.0, 75.0, 80.0}) {
        const io::TriangleMesh square = TiltedSquare(degrees);
        const io::PointCloud exact = RenderView(square, above, Ideal(), 1);
        ASSERT_GT(exact.size(), 1000u);
        double expected_dropped = 0.0;
        double variance = 0.0;
        for (const auto& c : exact.image_coords) {
            // The documented rule: none below 60 degrees, linear to every return at 85.
            const double angle =
                RayAngle(above, params.intrinsics, c.x(), c.y(), TiltedNormal(degrees)) * 180.0 /
                std::numbers::pi;
            const double p = std::clamp((angle - 60.0) / 25.0, 0.0, 1.0);
            expected_dropped += p;
            variance += p * (1.0 - p);
        }
        const DepthCamera camera(square, params);
        constexpr int kViews = 20;
        double dropped = 0.0;
        for (int seed = 1; seed <= kViews; ++seed) {
            const io::PointCloud noisy = camera.Render(above, static_cast<std::uint64_t>(seed));
            // No pixel outside the exact view: only drops.
            const std::set<int> exact_pixels = Pixels(exact);
            for (const int pixel : noisy.pixel) ASSERT_TRUE(exact_pixels.count(pixel));
            dropped += static_cast<double>(exact.size() - noisy.size());
        }
        EXPECT_NEAR(dropped, kViews * expected_dropped, 5.0 * std::sqrt(kViews * variance) + 1.0)
            << degrees << " degrees";
        const double share = dropped / (kViews * static_cast<double>(exact.size()));
        if (degrees <= 40.0) {
            EXPECT_EQ(dropped, 0.0) << degrees << " degrees";
        } else {
            EXPECT_GT(share, previous + 0.1) << degrees << " degrees";
        }
        previous = share;
    }
}

// A pixel just off the surface that measures it through lateral noise drops out by the angle of
// the surface it measures, as the surface's own pixels do: at 80 degrees about 80% of both.
TEST(NoiseModel, FrayedPixelsDropLikeTheSurfaceTheyMeasure) {
    const Viewpoint above{{0.0, 0.0, 1.5}, {0.0, 0.0, 0.0}};
    const io::TriangleMesh square = TiltedSquare(80.0);
    const std::set<int> exact = Pixels(RenderView(square, above, Ideal(), 1));
    RenderParams kept;
    kept.noise.dropout_start_deg = 90.0;
    kept.noise.dropout_end_deg = 90.0;
    const DepthCamera with_dropout(square, RenderParams{});
    const DepthCamera without_dropout(square, kept);
    std::array<double, 2> inside{};
    std::array<double, 2> outside{};
    for (int seed = 1; seed <= 20; ++seed) {
        for (int k = 0; k < 2; ++k) {
            const DepthCamera& camera = k == 0 ? with_dropout : without_dropout;
            for (const int pixel : camera.Render(above, static_cast<std::uint64_t>(seed)).pixel) {
                (exact.count(pixel) ? inside : outside)[static_cast<std::size_t>(k)] += 1.0;
            }
        }
    }
    ASSERT_GT(outside[1], 500.0);
    const double inside_kept = inside[0] / inside[1];
    const double outside_kept = outside[0] / outside[1];
    EXPECT_NEAR(inside_kept, 0.2, 0.05);
    EXPECT_NEAR(outside_kept, inside_kept, 0.05);
}

// Lateral noise moves each pixel's sample by N(0, sigma_L^2) pixels per axis: on a plane
// tilted 45 degrees about the camera's x axis the inverse depth is affine in the row, so each
// point's row offset is recovered exactly from its depth, and their spread is Nguyen et al.'s
// sigma_L(theta) = 0.8 + 0.035 theta / (pi/2 - theta) (0.835 px at 45 degrees). About 2e5
// offsets: relative standard error 0.16%, the clamp at 3 px takes 0.03%; tolerance 2%.
TEST(NoiseModel, LateralSpreadIsSigmaL) {
    RenderParams params;
    params.noise.axial_base = 0.0;
    params.noise.axial_quadratic = 0.0;
    params.noise.axial_angle = 0.0;
    params.noise.disparity_step = 0.0;
    const Viewpoint above{{0.0, 0.0, 1.5}, {0.0, 0.0, 0.0}};
    const io::TriangleMesh square = TiltedSquare(45.0);
    const io::PointCloud exact = RenderView(square, above, Ideal(), 1);
    std::vector<double> inverse_depth(640 * 480, 0.0);
    for (std::size_t i = 0; i < exact.size(); ++i) {
        inverse_depth[static_cast<std::size_t>(exact.pixel[i])] =
            1.0 / (1.5 - static_cast<double>(exact.points[i].z()));
    }
    const auto inner = [&](int col, int row) {  // 4 pixels inside the exact view
        for (int dr = -4; dr <= 4; ++dr) {
            for (int dc = -4; dc <= 4; ++dc) {
                const int r = row + dr;
                const int c = col + dc;
                if (r < 0 || r >= 480 || c < 0 || c >= 640) return false;
                if (inverse_depth[static_cast<std::size_t>(r * 640 + c)] == 0.0) return false;
            }
        }
        return true;
    };
    const int centre = 240 * 640 + 320;
    const double per_row = inverse_depth[centre + 640] - inverse_depth[centre];
    ASSERT_NE(per_row, 0.0);
    EXPECT_NEAR(inverse_depth[centre + 1], inverse_depth[centre], 1e-6);  // flat along rows

    const DepthCamera camera(square, params);
    double sum = 0.0;
    double squares = 0.0;
    double expected = 0.0;
    std::size_t n = 0;
    std::size_t outside = 0;
    for (int seed = 1; seed <= 10; ++seed) {
        const io::PointCloud noisy = camera.Render(above, static_cast<std::uint64_t>(seed));
        for (std::size_t i = 0; i < noisy.size(); ++i) {
            const int col = noisy.image_coords[i].x();
            const int row = noisy.image_coords[i].y();
            if (!inner(col, row)) {
                if (inverse_depth[static_cast<std::size_t>(noisy.pixel[i])] == 0.0) ++outside;
                continue;
            }
            const double measured = 1.0 / (1.5 - static_cast<double>(noisy.points[i].z()));
            const double offset =
                (measured - inverse_depth[static_cast<std::size_t>(noisy.pixel[i])]) / per_row;
            sum += offset;
            squares += offset * offset;
            const double sigma = params.noise.LateralSigma(
                RayAngle(above, params.intrinsics, col, row, TiltedNormal(45.0)));
            expected += sigma * sigma;
            ++n;
        }
    }
    ASSERT_GT(n, 150000u);
    const double mean = sum / static_cast<double>(n);
    const double spread = std::sqrt(squares / static_cast<double>(n) - mean * mean);
    const double sigma = std::sqrt(expected / static_cast<double>(n));
    EXPECT_NEAR(sigma, 0.8 + 0.035, 0.01);
    EXPECT_NEAR(spread, sigma, 0.02 * sigma);
    EXPECT_NEAR(mean, 0.0, 0.01);
    // Silhouettes fray outward too: pixels just off the exact view measure the plane.
    EXPECT_GT(outside, 100u);
}

// No return nearer than 0.4 m or farther than the range's end; an ideal camera has no range.
TEST(NoiseModel, DepthRangeLimits) {
    const auto near_square = FlatSquare(0.1f, 0.1f);
    const Viewpoint close{{0.0, 0.0, 0.45}, {0.0, 0.0, 0.0}};  // depth 0.35 m
    EXPECT_GT(RenderView(near_square, close, Ideal(), 1).size(), 10000u);
    EXPECT_EQ(RenderView(near_square, close, RenderParams{}, 1).size(), 0u);

    const auto far_square = FlatSquare(0.6f, 0.1f);
    const Viewpoint far{{0.0, 0.0, 5.6}, {0.0, 0.0, 0.0}};  // depth 5.5 m
    EXPECT_GT(RenderView(far_square, far, Ideal(), 1).size(), 1000u);
    RenderParams params;
    EXPECT_EQ(RenderView(far_square, far, params, 1).size(), 0u);
    params.noise.max_depth = 6.0;
    EXPECT_GT(RenderView(far_square, far, params, 1).size(), 1000u);
}

// ---- determinism ----

std::string FileBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <typename T>
bool SameBytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool SameCloud(const io::PointCloud& a, const io::PointCloud& b) {
    return SameBytes(a.points, b.points) && SameBytes(a.colours, b.colours) &&
           SameBytes(a.pixel, b.pixel) && SameBytes(a.image_coords, b.image_coords);
}

TEST(DepthCamera, TheSameSeedGivesTheSameBytes) {
    const auto sphere = IcoSphere({0.0f, 0.0f, 0.1f}, 0.1f, 4);
    const DepthCamera camera(sphere, RenderParams{});
    const auto viewpoints = SampleViewpoints({}, {0.0, 0.0, 0.1}, 8, 11);
    const io::PointCloud a = camera.Render(viewpoints[0], 7);
    const io::PointCloud b = camera.Render(viewpoints[0], 7);
    const io::PointCloud c = camera.Render(viewpoints[0], 8);
    EXPECT_GT(a.size(), 5000u);
    EXPECT_TRUE(SameCloud(a, b));
    EXPECT_FALSE(SameBytes(a.points, c.points));
    EXPECT_TRUE(SameCloud(a, RenderView(sphere, viewpoints[0], RenderParams{}, 7)));

    testing::TempDir dir;
    io::SavePcd(dir / "a.pcd", a);
    io::SavePcd(dir / "b.pcd", b);
    io::SavePcd(dir / "c.pcd", c);
    EXPECT_EQ(FileBytes(dir / "a.pcd"), FileBytes(dir / "b.pcd"));
    EXPECT_NE(FileBytes(dir / "a.pcd"), FileBytes(dir / "c.pcd"));

    // One camera shared by two threads renders what one thread does.
    std::vector<io::PointCloud> parallel(viewpoints.size());
    ParallelForDynamic(viewpoints.size(), 2,
                       [&](std::size_t i) { parallel[i] = camera.Render(viewpoints[i], 100 + i); });
    for (std::size_t i = 0; i < viewpoints.size(); ++i) {
        EXPECT_TRUE(SameCloud(parallel[i], camera.Render(viewpoints[i], 100 + i))) << i;
    }
}

// ---- the pipeline reads a rendered view ----

TEST(DepthCamera, TheFeaturePipelineReadsARenderedView) {
    const auto sphere = IcoSphere({0.0f, 0.0f, 0.1f}, 0.1f, 4);
    const io::PointCloud view =
        RenderView(sphere, {{0.0, -0.8, 0.5}, {0.0, 0.0, 0.1}}, RenderParams{}, 5);
    ASSERT_GT(view.size(), 5000u);
    const features::ViewFeatures described = features::ExtractFeatures(view, {});
    EXPECT_GT(described.keypoints.rows(), 10);
    EXPECT_EQ(described.spin_images.cols(), features::FeatureParams{}.Bins());
    for (Eigen::Index k = 0; k < described.spin_images.rows(); ++k) {
        EXPECT_NEAR(described.spin_images.row(k).sum(), 1.0f, 1e-4f);
    }
    EXPECT_EQ(described.colour.size(), 72);
    // A sphere of radius 0.1 seen from one side: every point within 0.1 of the centre (to the
    // noise), so the size channel's radius is under its diameter.
    EXPECT_GT(described.radius, 0.08f);
    EXPECT_LT(described.radius, 0.2f);

    // Through a PCD file with its VIEWPOINT: the same cloud, the same features.
    testing::TempDir dir;
    io::SavePcd(dir / "view.pcd", view);
    const io::PointCloud loaded = io::LoadPcd(dir / "view.pcd");
    EXPECT_TRUE(SameBytes(loaded.points, view.points));
    EXPECT_TRUE(SameBytes(loaded.image_coords, view.image_coords));
    EXPECT_TRUE(loaded.sensor_origin.isApprox(view.sensor_origin));
    EXPECT_TRUE(loaded.sensor_orientation.isApprox(view.sensor_orientation));
    const features::ViewFeatures again = features::ExtractFeatures(loaded, {});
    EXPECT_TRUE(again.spin_images.isApprox(described.spin_images));
}

// ---- placement and viewpoints ----

TEST(PlaceOnTable, ScalesCentresAndRests) {
    io::TriangleMesh mesh = Box({1.0f, -2.0f, 5.0f}, {3.0f, 4.0f, 6.0f});
    const io::TriangleMesh placed = PlaceOnTable(mesh, 0.5);
    ASSERT_EQ(placed.vertices.size(), mesh.vertices.size());
    EXPECT_EQ(placed.faces, mesh.faces);
    EXPECT_EQ(placed.face_colours, mesh.face_colours);
    const auto [low, high] = placed.Bounds();
    EXPECT_EQ(low, Eigen::Vector3f(-0.5f, -1.5f, 0.0f));
    EXPECT_EQ(high, Eigen::Vector3f(0.5f, 1.5f, 0.5f));
    EXPECT_THROW(PlaceOnTable(mesh, 0.0), InvalidArgument);
    EXPECT_THROW(PlaceOnTable(mesh, -1.0), InvalidArgument);
    EXPECT_THROW(PlaceOnTable(mesh, std::nan("")), InvalidArgument);
    EXPECT_THROW(PlaceOnTable(mesh, 1e300), InvalidInput);
    EXPECT_THROW(PlaceOnTable(io::TriangleMesh{}, 1.0), InvalidInput);
}

TEST(PlaceOnTable, YUpMeshesTurnZUp) {
    io::TriangleMesh mesh;
    testing::AddTriangle(mesh, {1, 2, 3}, {0, 1, 0}, {0, 0, 1});
    const io::TriangleMesh turned = YUpToZUp(mesh);
    EXPECT_EQ(turned.vertices[0], Eigen::Vector3f(1, -3, 2));
    EXPECT_EQ(turned.vertices[1], Eigen::Vector3f(0, 0, 1));  // y up becomes z up
    EXPECT_EQ(turned.vertices[2], Eigen::Vector3f(0, -1, 0));
}

TEST(SampleViewpoints, StayInTheRangeAndLookAtTheTarget) {
    ViewpointRange range;
    range.min_elevation_deg = 20.0;
    range.max_elevation_deg = 50.0;
    range.min_distance = 0.7;
    range.max_distance = 1.2;
    const Eigen::Vector3d target(0.1, -0.2, 0.15);
    const auto viewpoints = SampleViewpoints(range, target, 2000, 9);
    ASSERT_EQ(viewpoints.size(), 2000u);
    std::array<int, 4> quadrants{};
    double min_e = 90.0;
    double max_e = 0.0;
    for (const Viewpoint& v : viewpoints) {
        EXPECT_EQ(v.target, target);
        const Eigen::Vector3d offset = v.eye - target;
        const double distance = offset.norm();
        EXPECT_GE(distance, 0.7 - 1e-12);
        EXPECT_LE(distance, 1.2 + 1e-12);
        const double elevation = std::asin(offset.z() / distance) * 180.0 / std::numbers::pi;
        EXPECT_GE(elevation, 20.0 - 1e-9);
        EXPECT_LE(elevation, 50.0 + 1e-9);
        min_e = std::min(min_e, elevation);
        max_e = std::max(max_e, elevation);
        ++quadrants[(offset.x() >= 0 ? 0 : 1) + (offset.y() >= 0 ? 0 : 2)];
        EXPECT_GT(v.eye.z(), 0.0);
    }
    EXPECT_LT(min_e, 21.0);
    EXPECT_GT(max_e, 49.0);
    for (const int q : quadrants) EXPECT_GT(q, 400);  // uniform azimuth: about 500 each
    // Seeded, and the first views of a larger count are the same views.
    const auto again = SampleViewpoints(range, target, 10, 9);
    for (std::size_t i = 0; i < again.size(); ++i) EXPECT_EQ(again[i].eye, viewpoints[i].eye);
    EXPECT_NE(SampleViewpoints(range, target, 1, 10)[0].eye, viewpoints[0].eye);
    EXPECT_TRUE(SampleViewpoints(range, target, 0, 9).empty());
    EXPECT_THROW(SampleViewpoints(range, target, -1, 9), InvalidArgument);
    EXPECT_THROW(SampleViewpoints(range, {0, std::nan(""), 0}, 1, 9), InvalidArgument);
}

// ---- parameter checks ----

template <typename T, typename Change>
void ExpectInvalid(Change change, const std::string& named) {
    T params;
    change(params);
    try {
        params.Validate();
        ADD_FAILURE() << "no error for " << named;
    } catch (const InvalidArgument& error) {
        EXPECT_NE(std::string(error.what()).find(named), std::string::npos) << error.what();
    }
}

TEST(Validate, NamesTheField) {
    const double nan = std::nan("");
    RenderParams{}.Validate();
    ExpectInvalid<Intrinsics>([](auto& p) { p.width = 0; }, "width");
    ExpectInvalid<Intrinsics>([](auto& p) { p.height = 9000; }, "height");
    ExpectInvalid<Intrinsics>([&](auto& p) { p.fx = nan; }, "fx");
    ExpectInvalid<Intrinsics>([](auto& p) { p.fy = -1.0; }, "fy");
    ExpectInvalid<Intrinsics>([](auto& p) { p.cx = 1e9; }, "cx");
    ExpectInvalid<Intrinsics>([&](auto& p) { p.cy = nan; }, "cy");
    ExpectInvalid<ViewpointRange>([](auto& p) { p.min_elevation_deg = 0.0; }, "elevation");
    ExpectInvalid<ViewpointRange>([](auto& p) { p.max_elevation_deg = 95.0; }, "elevation");
    ExpectInvalid<ViewpointRange>([](auto& p) { p.min_elevation_deg = 80.0; }, "elevation");
    ExpectInvalid<ViewpointRange>([](auto& p) { p.min_distance = 0.0; }, "distance");
    ExpectInvalid<ViewpointRange>([](auto& p) { p.max_distance = 0.5; }, "distance");
    ExpectInvalid<ViewpointRange>([&](auto& p) { p.max_distance = nan; }, "max_distance");
    ExpectInvalid<NoiseParams>([](auto& p) { p.axial_base = -0.001; }, "axial_base");
    ExpectInvalid<NoiseParams>([&](auto& p) { p.lateral_angle = nan; }, "lateral_angle");
    ExpectInvalid<NoiseParams>([](auto& p) { p.max_lateral = 20.0; }, "max_lateral");
    ExpectInvalid<NoiseParams>([](auto& p) { p.baseline = 0.0; }, "baseline");
    ExpectInvalid<NoiseParams>([](auto& p) { p.disparity_step = -0.125; }, "disparity_step");
    ExpectInvalid<NoiseParams>([](auto& p) { p.dropout_start_deg = 88.0; }, "dropout");
    ExpectInvalid<NoiseParams>([](auto& p) { p.dropout_end_deg = 91.0; }, "dropout");
    ExpectInvalid<NoiseParams>([](auto& p) { p.min_depth = 6.0; }, "depth range");
    ExpectInvalid<RenderParams>([](auto& p) { p.intrinsics.width = -3; }, "width");
    ExpectInvalid<RenderParams>([](auto& p) { p.noise.max_depth = 200.0; }, "depth range");
}

TEST(Validate, BadViewpointsAndMeshes) {
    const auto cube = Box({-0.05f, -0.05f, 0.0f}, {0.05f, 0.05f, 0.1f});
    const DepthCamera camera(cube, RenderParams{});
    EXPECT_EQ(camera.triangles(), 12u);
    EXPECT_THROW(camera.Render({{0.0, -1.0, -0.1}, {0.0, 0.0, 0.0}}, 1), InvalidArgument);
    EXPECT_THROW(camera.Render({{0.0, 0.0, 0.5}, {0.0, 0.0, 0.5}}, 1), InvalidArgument);
    EXPECT_THROW(camera.Render({{0.0, std::nan(""), 0.5}, {0.0, 0.0, 0.0}}, 1), InvalidArgument);
    EXPECT_THROW(CameraToWorld({{1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}}), InvalidArgument);

    RenderParams bad;
    bad.intrinsics.fx = 0.0;
    EXPECT_THROW(DepthCamera(cube, bad), InvalidArgument);
    EXPECT_THROW(DepthCamera(io::TriangleMesh{}, RenderParams{}), InvalidInput);
    io::TriangleMesh broken = cube;
    broken.faces[3][1] = 99;
    EXPECT_THROW(DepthCamera(broken, RenderParams{}), InvalidInput);
    broken = cube;
    broken.vertices[2].x() = std::nanf("");
    EXPECT_THROW(DepthCamera(broken, RenderParams{}), InvalidInput);
    broken = cube;
    broken.face_colours.pop_back();
    EXPECT_THROW(DepthCamera(broken, RenderParams{}), InvalidInput);
    broken = cube;
    for (auto& f : broken.faces) f = {0, 0, 1};  // no area anywhere
    EXPECT_THROW(DepthCamera(broken, RenderParams{}), InvalidInput);
}

// A view that misses the mesh is an empty cloud with the camera's pose.
TEST(DepthCamera, AViewAwayFromTheMeshIsEmpty) {
    const auto cube = Box({-0.05f, -0.05f, 0.0f}, {0.05f, 0.05f, 0.1f});
    const io::PointCloud cloud =
        RenderView(cube, {{0.0, -1.0, 0.5}, {0.0, -2.0, 0.5}}, RenderParams{}, 1);
    EXPECT_TRUE(cloud.empty());
    EXPECT_EQ(cloud.width, 0);
    EXPECT_TRUE(cloud.sensor_origin.isApprox(Eigen::Vector3f(0.0f, -1.0f, 0.5f)));
}

}  // namespace
}  // namespace oe3d::camera
