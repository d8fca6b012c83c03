#include "scene_image.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "oe3d/core/error.h"

namespace oe3d::server {
namespace {

constexpr std::uint8_t kBackground = 32;  // grey of pixels no point falls on

// Grey levels for a cloud without colour: near is bright.
std::uint8_t DepthGrey(float depth, float near, float far) {
    if (!(far > near)) return 160;
    const float t = std::clamp((depth - near) / (far - near), 0.0f, 1.0f);
    return static_cast<std::uint8_t>(230.0f - 170.0f * t);
}

SceneImage CameraImage(const io::PointCloud& scene, const scene::Segmentation& segmentation) {
    SceneImage image;
    image.width = scene.width;
    image.height = scene.height;
    image.camera = true;
    const std::size_t pixels = static_cast<std::size_t>(image.width) * image.height;
    image.rgb.assign(pixels * 3, kBackground);
    image.owner.assign(pixels, -1);
    float near = std::numeric_limits<float>::max(), far = 0.0f;
    if (!scene.has_colour()) {
        for (const auto& p : scene.points) {
            near = std::min(near, p.norm());
            far = std::max(far, p.norm());
        }
    }
    for (std::size_t i = 0; i < scene.size(); ++i) {
        const auto pixel = static_cast<std::size_t>(scene.pixel[i]);
        if (pixel >= pixels) continue;
        if (scene.has_colour()) {
            for (int c = 0; c < 3; ++c) image.rgb[pixel * 3 + c] = scene.colours[i][c];
        } else {
            const std::uint8_t g = DepthGrey(scene.points[i].norm(), near, far);
            for (int c = 0; c < 3; ++c) image.rgb[pixel * 3 + c] = g;
        }
    }
    for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
        for (int i : segmentation.objects[o].indices) {
            const auto pixel = static_cast<std::size_t>(scene.pixel[static_cast<std::size_t>(i)]);
            if (pixel < pixels) image.owner[pixel] = static_cast<std::int16_t>(o);
        }
    }
    return image;
}

// From above: each point projected onto the table plane (u right, v up), higher points drawn
// over lower ones, each as a 2 x 2 pixel square; the extent is that of the table and objects.
SceneImage TopImage(const io::PointCloud& scene, const scene::Segmentation& segmentation,
                    int max_side) {
    const auto [u, v] = scene::PlaneBasis(segmentation.plane);
    float u_min = std::numeric_limits<float>::max(), v_min = u_min;
    float u_max = -u_min, v_max = -u_min;
    const auto extend = [&](int i) {
        const Eigen::Vector3f& p = scene.points[static_cast<std::size_t>(i)];
        const float a = u.dot(p), b = v.dot(p);
        u_min = std::min(u_min, a);
        u_max = std::max(u_max, a);
        v_min = std::min(v_min, b);
        v_max = std::max(v_max, b);
    };
    for (int i : segmentation.table_indices) extend(i);
    for (const auto& object : segmentation.objects) {
        for (int i : object.indices) extend(i);
    }
    if (!(u_max > u_min) || !(v_max > v_min)) {
        u_min = v_min = -1.0f;
        u_max = v_max = 1.0f;
    }
    const float margin = 0.03f * std::max(u_max - u_min, v_max - v_min);
    u_min -= margin;
    v_min -= margin;
    u_max += margin;
    v_max += margin;
    const float scale = static_cast<float>(max_side) / std::max(u_max - u_min, v_max - v_min);
    SceneImage image;
    image.camera = false;
    image.width = std::clamp(static_cast<int>(std::ceil((u_max - u_min) * scale)), 1, max_side);
    image.height = std::clamp(static_cast<int>(std::ceil((v_max - v_min) * scale)), 1, max_side);
    const std::size_t pixels = static_cast<std::size_t>(image.width) * image.height;
    image.rgb.assign(pixels * 3, kBackground);
    image.owner.assign(pixels, -1);
    std::vector<float> top(pixels, -std::numeric_limits<float>::max());
    std::vector<std::int16_t> owner_of(scene.size(), -1);
    for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
        for (int i : segmentation.objects[o].indices) {
            owner_of[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(o);
        }
    }
    for (std::size_t i = 0; i < scene.size(); ++i) {
        const Eigen::Vector3f& p = scene.points[i];
        const float height = segmentation.plane.SignedDistance(p);
        const int col = static_cast<int>((u.dot(p) - u_min) * scale);
        const int row = static_cast<int>((v_max - v.dot(p)) * scale);
        std::array<std::uint8_t, 3> colour;
        if (scene.has_colour()) {
            colour = scene.colours[i];
        } else {
            const std::uint8_t g =
                static_cast<std::uint8_t>(std::clamp(90.0f + 600.0f * height, 60.0f, 240.0f));
            colour = {g, g, g};
        }
        for (int dr = 0; dr < 2; ++dr) {
            for (int dc = 0; dc < 2; ++dc) {
                const int r = row + dr, c = col + dc;
                if (r < 0 || c < 0 || r >= image.height || c >= image.width) continue;
                const std::size_t pixel = static_cast<std::size_t>(r) * image.width + c;
                if (height <= top[pixel]) continue;
                top[pixel] = height;
                for (int k = 0; k < 3; ++k) image.rgb[pixel * 3 + k] = colour[k];
                image.owner[pixel] = owner_of[i];
            }
        }
    }
    return image;
}

struct SurfaceDeleter {
    void operator()(cairo_surface_t* surface) const { cairo_surface_destroy(surface); }
};

cairo_status_t AppendBytes(void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
}

template <typename T>
void Append(std::string& out, const T& value) {
    // Little-endian on every machine this runs on (x86-64, aarch64).
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out.append(bytes, sizeof(T));
}

}  // namespace

SceneImage MakeSceneImage(const io::PointCloud& scene, const scene::Segmentation& segmentation,
                          int max_side) {
    const bool camera = scene.organized() && scene.pixel.size() == scene.size() &&
                        scene.width > 0 && scene.width <= 8192 && scene.height <= 8192;
    return camera ? CameraImage(scene, segmentation) : TopImage(scene, segmentation, max_side);
}

std::vector<std::vector<PixelRun>> ObjectRuns(const SceneImage& image, std::size_t objects) {
    std::vector<std::vector<PixelRun>> runs(objects);
    for (int row = 0; row < image.height; ++row) {
        const std::int16_t* line = image.owner.data() + static_cast<std::size_t>(row) * image.width;
        int col = 0;
        while (col < image.width) {
            const std::int16_t o = line[col];
            int end = col;
            while (end + 1 < image.width && line[end + 1] == o) ++end;
            if (o >= 0 && static_cast<std::size_t>(o) < objects) {
                runs[static_cast<std::size_t>(o)].push_back({row, col, end});
            }
            col = end + 1;
        }
    }
    return runs;
}

std::string EncodePng(const SceneImage& image) {
    std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
        cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height));
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
        throw IoError(std::string("scene image: ") +
                      cairo_status_to_string(cairo_surface_status(surface.get())));
    }
    cairo_surface_flush(surface.get());
    unsigned char* data = cairo_image_surface_get_data(surface.get());
    const int stride = cairo_image_surface_get_stride(surface.get());
    for (int row = 0; row < image.height; ++row) {
        auto* out =
            reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(row) * stride);
        const std::uint8_t* in = image.rgb.data() + static_cast<std::size_t>(row) * image.width * 3;
        for (int col = 0; col < image.width; ++col) {
            out[col] = (std::uint32_t{in[col * 3]} << 16) | (std::uint32_t{in[col * 3 + 1]} << 8) |
                       std::uint32_t{in[col * 3 + 2]};
        }
    }
    cairo_surface_mark_dirty(surface.get());
    std::string png;
    const cairo_status_t status =
        cairo_surface_write_to_png_stream(surface.get(), AppendBytes, &png);
    if (status != CAIRO_STATUS_SUCCESS) {
        throw IoError(std::string("scene image: cannot encode PNG: ") +
                      cairo_status_to_string(status));
    }
    return png;
}

std::string EncodePoints(const io::PointCloud& scene, const scene::Segmentation& segmentation,
                         std::size_t max_points) {
    const std::size_t step = std::max<std::size_t>(1, (scene.size() + max_points - 1) / max_points);
    std::vector<std::int16_t> owner(scene.size(), -1);
    for (int i : segmentation.table_indices) owner[static_cast<std::size_t>(i)] = -2;
    for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
        for (int i : segmentation.objects[o].indices) {
            owner[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(o);
        }
    }
    std::vector<std::size_t> chosen;
    for (std::size_t i = 0; i < scene.size(); i += step) chosen.push_back(i);
    const auto n = static_cast<std::uint32_t>(chosen.size());
    std::string out;
    out.reserve(4 + n * 17 + 1);
    Append(out, n);
    for (std::size_t i : chosen) {
        for (int k = 0; k < 3; ++k) Append(out, scene.points[i][k]);
    }
    for (std::size_t i : chosen) {
        if (scene.has_colour()) {
            out.append(reinterpret_cast<const char*>(scene.colours[i].data()), 3);
        } else {
            out.append(3, static_cast<char>(170));
        }
    }
    if (n % 2 == 1) out.push_back('\0');
    for (std::size_t i : chosen) Append(out, owner[i]);
    return out;
}

}  // namespace oe3d::server
