#include "marker_drawing.h"

#include <cairo.h>

#include <cmath>
#include <memory>

#include "oe3d/core/error.h"
#include "oe3d/io/cloud_file.h"

namespace oe3d::ros_node {
namespace {

struct SurfaceDeleter {
    void operator()(cairo_surface_t* surface) const { cairo_surface_destroy(surface); }
};
struct ContextDeleter {
    void operator()(cairo_t* context) const { cairo_destroy(context); }
};

// Pinhole intrinsics: pixel = (fx x / z + cx, fy y / z + cy).
struct Intrinsics {
    double fx = 0.0, cx = 0.0, fy = 0.0, cy = 0.0;
};

// Least squares of pixel = f t + c over the points (t = x / z or y / z).
bool FitLine(const std::vector<double>& t, const std::vector<double>& pixel, double* f, double* c) {
    const double n = static_cast<double>(t.size());
    double st = 0, sp = 0, stt = 0, stp = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
        st += t[i];
        sp += pixel[i];
        stt += t[i] * t[i];
        stp += t[i] * pixel[i];
    }
    const double denominator = n * stt - st * st;
    if (!(std::abs(denominator) > 0.0)) return false;
    *f = (n * stp - st * sp) / denominator;
    *c = (sp - *f * st) / n;
    return std::isfinite(*f) && std::isfinite(*c) && *f > 0.0;
}

Intrinsics Fit(const io::PointCloud& cloud, const std::string& name) {
    std::vector<double> tx, ty, cols, rows;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3f& p = cloud.points[i];
        if (!(p.z() > 0.0f)) continue;
        tx.push_back(p.x() / p.z());
        ty.push_back(p.y() / p.z());
        cols.push_back(cloud.pixel[i] % cloud.width);
        rows.push_back(cloud.pixel[i] / cloud.width);
    }
    Intrinsics k;
    if (tx.size() < 2 || !FitLine(tx, cols, &k.fx, &k.cx) || !FitLine(ty, rows, &k.fy, &k.cy)) {
        throw InvalidInput(name + ": the camera's intrinsics cannot be fitted to its points");
    }
    return k;
}

}  // namespace

void DrawMarkers(const std::filesystem::path& scene, const std::vector<DrawnSegment>& segments,
                 const std::vector<DrawnText>& texts, const std::filesystem::path& png) {
    const io::PointCloud cloud = io::LoadCloud(scene);
    if (!cloud.organized()) throw InvalidInput(scene.string() + ": not an organized cloud");
    const Intrinsics k = Fit(cloud, scene.string());
    const int width = cloud.width;
    const int height = cloud.height;
    std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
        cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
    std::unique_ptr<cairo_t, ContextDeleter> context(cairo_create(surface.get()));
    cairo_t* cr = context.get();
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    cairo_paint(cr);
    cairo_surface_flush(surface.get());
    unsigned char* pixels = cairo_image_surface_get_data(surface.get());
    const int stride = cairo_image_surface_get_stride(surface.get());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const int col = cloud.pixel[i] % width;
        const int row = cloud.pixel[i] / width;
        auto* p = reinterpret_cast<std::uint32_t*>(pixels + row * stride) + col;
        const auto& c =
            cloud.has_colour() ? cloud.colours[i] : std::array<std::uint8_t, 3>{128, 128, 128};
        *p = (std::uint32_t{c[0]} << 16) | (std::uint32_t{c[1]} << 8) | std::uint32_t{c[2]};
    }
    cairo_surface_mark_dirty(surface.get());

    const auto project = [&](const std::array<double, 3>& v, double* x, double* y) {
        if (!(v[2] > 1e-6)) return false;
        *x = k.fx * v[0] / v[2] + k.cx + 0.5;  // pixel centres at .5
        *y = k.fy * v[1] / v[2] + k.cy + 0.5;
        return true;
    };
    cairo_set_line_width(cr, 2.0);
    for (const DrawnSegment& s : segments) {
        double ax, ay, bx, by;
        if (!project(s.a, &ax, &ay) || !project(s.b, &bx, &by)) continue;
        cairo_set_source_rgb(cr, s.colour[0], s.colour[1], s.colour[2]);
        cairo_move_to(cr, ax, ay);
        cairo_line_to(cr, bx, by);
        cairo_stroke(cr);
    }
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 13.0);
    for (const DrawnText& t : texts) {
        double x, y;
        if (!project(t.position, &x, &y)) continue;
        cairo_text_extents_t extents;
        cairo_text_extents(cr, t.text.c_str(), &extents);
        const double w = extents.x_advance + 6.0;
        const double h = 17.0;
        cairo_set_source_rgb(cr, t.colour[0], t.colour[1], t.colour[2]);
        cairo_rectangle(cr, x - w / 2, y - h / 2, w, h);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
        cairo_move_to(cr, x - w / 2 + 3.0, y + h / 2 - 4.5);
        cairo_show_text(cr, t.text.c_str());
    }
    cairo_surface_flush(surface.get());
    if (cairo_surface_write_to_png(surface.get(), png.c_str()) != CAIRO_STATUS_SUCCESS) {
        throw IoError(png.string() + ": cannot write the PNG");
    }
}

}  // namespace oe3d::ros_node
