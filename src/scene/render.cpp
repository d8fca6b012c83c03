#include "oe3d/scene/render.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "oe3d/core/error.h"

namespace oe3d::scene {
namespace {

using Rgb = std::array<double, 3>;

// Distinct colours for objects (Okabe-Ito, readable by colour-blind readers), cycled.
constexpr std::array<Rgb, 7> kPalette = {{{0.90, 0.62, 0.00},
                                          {0.34, 0.71, 0.91},
                                          {0.00, 0.62, 0.45},
                                          {0.94, 0.89, 0.26},
                                          {0.00, 0.45, 0.70},
                                          {0.84, 0.37, 0.00},
                                          {0.80, 0.47, 0.65}}};
constexpr Rgb kUnknownColour = {0.75, 0.75, 0.75};

struct SurfaceDeleter {
    void operator()(cairo_surface_t* surface) const { cairo_surface_destroy(surface); }
};
struct ContextDeleter {
    void operator()(cairo_t* context) const { cairo_destroy(context); }
};

Rgb ObjectColour(const std::vector<ObjectLabel>& labels, std::size_t i) {
    if (labels[i].unknown) return kUnknownColour;
    return kPalette[i % kPalette.size()];
}

constexpr double kLabelPad = 3.0;
constexpr double kLabelHeight = 17.0;

void SetLabelFont(cairo_t* cr) {
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 13.0);
}

// The size of a label's filled box.
Rect LabelSize(cairo_t* cr, const std::string& text) {
    SetLabelFont(cr);
    cairo_text_extents_t extents;
    cairo_text_extents(cr, text.c_str(), &extents);
    return {0.0, 0.0, extents.x_advance + 2 * kLabelPad, kLabelHeight};
}

// A label in a filled box at `where`.
void DrawLabel(cairo_t* cr, const std::string& text, const Rect& where, const Rgb& colour) {
    SetLabelFont(cr);
    cairo_set_source_rgb(cr, colour[0], colour[1], colour[2]);
    cairo_rectangle(cr, where.x, where.y, where.w, where.h);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    cairo_move_to(cr, where.x + kLabelPad, where.y + where.h - 4.5);
    cairo_show_text(cr, text.c_str());
}

// An object's outline and its label's text and colour.
struct Outlined {
    Rect box;
    std::string text;
    Rgb colour;
};

// Places and draws the labels of the outlined objects.
void DrawLabels(cairo_t* cr, const std::vector<Outlined>& objects, int width, int height) {
    std::vector<Rect> boxes, sizes;
    for (const auto& object : objects) {
        boxes.push_back(object.box);
        sizes.push_back(LabelSize(cr, object.text));
    }
    const auto places = PlaceLabels(boxes, sizes, width, height);
    for (std::size_t o = 0; o < objects.size(); ++o) {
        DrawLabel(cr, objects[o].text, places[o], objects[o].colour);
    }
}

void WritePng(cairo_surface_t* surface, const std::filesystem::path& path) {
    cairo_surface_flush(surface);
    const cairo_status_t status = cairo_surface_write_to_png(surface, path.c_str());
    if (status != CAIRO_STATUS_SUCCESS) {
        throw IoError(path.string() + ": cannot write PNG: " + cairo_status_to_string(status));
    }
}

std::unique_ptr<cairo_surface_t, SurfaceDeleter> NewSurface(int width, int height,
                                                            const std::filesystem::path& path) {
    std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
        cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
        throw IoError(path.string() + ": cannot create a " + std::to_string(width) + "x" +
                      std::to_string(height) + " picture");
    }
    return surface;
}

void SetPixel(cairo_surface_t* surface, int x, int y, const Rgb& rgb) {
    const int stride = cairo_image_surface_get_stride(surface);
    auto* row = reinterpret_cast<std::uint32_t*>(cairo_image_surface_get_data(surface) +
                                                 static_cast<std::ptrdiff_t>(y) * stride);
    const auto channel = [](double v) {
        return static_cast<std::uint32_t>(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5);
    };
    row[x] = (channel(rgb[0]) << 16) | (channel(rgb[1]) << 8) | channel(rgb[2]);
}

Rgb PointColour(const io::PointCloud& scene, std::size_t i, float depth_min, float depth_max) {
    if (scene.has_colour()) {
        const auto& c = scene.colours[i];
        return {c[0] / 255.0, c[1] / 255.0, c[2] / 255.0};
    }
    const float span = std::max(depth_max - depth_min, 1e-6f);
    const double grey = 1.0 - 0.8 * static_cast<double>((scene.points[i].z() - depth_min) / span);
    return {grey, grey, grey};
}

void RenderCameraImage(const io::PointCloud& scene, const Segmentation& segmentation,
                       const std::vector<ObjectLabel>& labels, const std::filesystem::path& path) {
    const int width = scene.width;
    const int height = scene.height;
    auto surface = NewSurface(width, height, path);
    float depth_min = std::numeric_limits<float>::max();
    float depth_max = std::numeric_limits<float>::lowest();
    for (const auto& p : scene.points) {
        depth_min = std::min(depth_min, p.z());
        depth_max = std::max(depth_max, p.z());
    }
    for (std::size_t i = 0; i < scene.size(); ++i) {
        const int pixel = scene.pixel[i];
        if (pixel < 0 || pixel >= width * height) continue;
        SetPixel(surface.get(), pixel % width, pixel / width,
                 PointColour(scene, i, depth_min, depth_max));
    }
    // Outline: the object's pixels with a 4-neighbour outside the object, two pixels thick.
    std::vector<int> owner(static_cast<std::size_t>(width) * height, -1);
    for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
        for (int i : segmentation.objects[o].indices) {
            const int pixel = scene.pixel[static_cast<std::size_t>(i)];
            if (pixel >= 0 && pixel < width * height) {
                owner[static_cast<std::size_t>(pixel)] = static_cast<int>(o);
            }
        }
    }
    const auto owner_at = [&](int x, int y) {
        if (x < 0 || y < 0 || x >= width || y >= height) return -1;
        return owner[static_cast<std::size_t>(y) * width + x];
    };
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const int o = owner_at(x, y);
            if (o < 0) continue;
            bool edge = false;
            for (int r = 1; r <= 2 && !edge; ++r) {
                edge = owner_at(x - r, y) != o || owner_at(x + r, y) != o ||
                       owner_at(x, y - r) != o || owner_at(x, y + r) != o;
            }
            if (edge) {
                SetPixel(surface.get(), x, y, ObjectColour(labels, static_cast<std::size_t>(o)));
            }
        }
    }
    cairo_surface_mark_dirty(surface.get());
    std::unique_ptr<cairo_t, ContextDeleter> context(cairo_create(surface.get()));
    cairo_t* cr = context.get();
    std::vector<Outlined> outlined;
    for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
        const auto& object = segmentation.objects[o];
        if (!object.box) continue;
        const Rgb colour = ObjectColour(labels, o);
        const auto& box = *object.box;
        cairo_set_source_rgb(cr, colour[0], colour[1], colour[2]);
        cairo_set_line_width(cr, 1.0);
        const double dash[] = {4.0, 3.0};
        cairo_set_dash(cr, dash, 2, 0.0);
        const Rect outline{box.col_min - 3.5, box.row_min - 3.5, box.col_max - box.col_min + 7.0,
                           box.row_max - box.row_min + 7.0};
        cairo_rectangle(cr, outline.x, outline.y, outline.w, outline.h);
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0.0);
        outlined.push_back({outline, labels[o].text, colour});
    }
    DrawLabels(cr, outlined, width, height);
    WritePng(surface.get(), path);
}

void RenderTopView(const io::PointCloud& scene, const Segmentation& segmentation,
                   const std::vector<ObjectLabel>& labels, const std::filesystem::path& path) {
    const auto [u, v] = PlaneBasis(segmentation.plane);
    // The view: the table's hull (or every point when there is none) plus a margin.
    Eigen::Vector2f low = Eigen::Vector2f::Constant(std::numeric_limits<float>::max());
    Eigen::Vector2f high = Eigen::Vector2f::Constant(std::numeric_limits<float>::lowest());
    const auto grow = [&](const Eigen::Vector2f& q) {
        low = low.cwiseMin(q);
        high = high.cwiseMax(q);
    };
    for (const auto& q : segmentation.hull) grow(q);
    for (const auto& object : segmentation.objects) {
        for (int i : object.indices) {
            const auto& p = scene.points[static_cast<std::size_t>(i)];
            grow({u.dot(p), v.dot(p)});
        }
    }
    if (!(low.x() <= high.x())) {
        for (const auto& p : scene.points) grow({u.dot(p), v.dot(p)});
    }
    if (!(low.x() <= high.x())) {
        throw InvalidInput(path.string() + ": nothing to draw, the scene is empty");
    }
    const float margin = 0.03f;
    low -= Eigen::Vector2f::Constant(margin);
    high += Eigen::Vector2f::Constant(margin);
    const float extent = std::max({high.x() - low.x(), high.y() - low.y(), 1e-3f});
    const float scale = 800.0f / extent;  // pixels per metre
    const int width = std::max(64, static_cast<int>((high.x() - low.x()) * scale) + 1);
    const int height = std::max(64, static_cast<int>((high.y() - low.y()) * scale) + 1);
    auto surface = NewSurface(width, height, path);
    const auto to_image = [&](const Eigen::Vector3f& p) {
        return Eigen::Vector2d((u.dot(p) - low.x()) * scale, (high.y() - v.dot(p)) * scale);
    };
    float depth_min = std::numeric_limits<float>::max();
    float depth_max = std::numeric_limits<float>::lowest();
    for (const auto& p : scene.points) {
        depth_min = std::min(depth_min, p.z());
        depth_max = std::max(depth_max, p.z());
    }
    // Points from the lowest to the highest above the table, so that tops are visible.
    std::vector<std::pair<float, std::uint32_t>> order;
    order.reserve(scene.size());
    for (std::size_t i = 0; i < scene.size(); ++i) {
        order.emplace_back(segmentation.plane.SignedDistance(scene.points[i]),
                           static_cast<std::uint32_t>(i));
    }
    std::sort(order.begin(), order.end());
    for (const auto& [h, i] : order) {
        const auto q = to_image(scene.points[i]);
        const int x = static_cast<int>(q.x());
        const int y = static_cast<int>(q.y());
        if (x < 0 || y < 0 || x >= width || y >= height) continue;
        SetPixel(surface.get(), x, y, PointColour(scene, i, depth_min, depth_max));
    }
    cairo_surface_mark_dirty(surface.get());
    std::unique_ptr<cairo_t, ContextDeleter> context(cairo_create(surface.get()));
    cairo_t* cr = context.get();
    // The table's hull, thin and white.
    if (segmentation.hull.size() >= 3) {
        cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
        cairo_set_line_width(cr, 1.0);
        for (std::size_t k = 0; k < segmentation.hull.size(); ++k) {
            const auto& q = segmentation.hull[k];
            const double x = (q.x() - low.x()) * scale;
            const double y = (high.y() - q.y()) * scale;
            if (k == 0)
                cairo_move_to(cr, x, y);
            else
                cairo_line_to(cr, x, y);
        }
        cairo_close_path(cr);
        cairo_stroke(cr);
    }
    std::vector<Outlined> outlined;
    for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
        const auto& object = segmentation.objects[o];
        Eigen::Vector2d box_low = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
        Eigen::Vector2d box_high = -box_low;
        for (int i : object.indices) {
            const auto q = to_image(scene.points[static_cast<std::size_t>(i)]);
            box_low = box_low.cwiseMin(q);
            box_high = box_high.cwiseMax(q);
        }
        const Rgb colour = ObjectColour(labels, o);
        cairo_set_source_rgb(cr, colour[0], colour[1], colour[2]);
        cairo_set_line_width(cr, 2.0);
        const Rect outline{box_low.x() - 3, box_low.y() - 3, box_high.x() - box_low.x() + 6,
                           box_high.y() - box_low.y() + 6};
        cairo_rectangle(cr, outline.x, outline.y, outline.w, outline.h);
        cairo_stroke(cr);
        outlined.push_back({outline, labels[o].text, colour});
    }
    DrawLabels(cr, outlined, width, height);
    WritePng(surface.get(), path);
}

}  // namespace

std::vector<Rect> PlaceLabels(const std::vector<Rect>& boxes, const std::vector<Rect>& sizes,
                              int width, int height) {
    if (boxes.size() != sizes.size()) {
        throw InvalidArgument("PlaceLabels: " + std::to_string(sizes.size()) + " labels for " +
                              std::to_string(boxes.size()) + " boxes");
    }
    constexpr double kGap = 2.0;  // between a label and its box, and between labels
    std::vector<Rect> placed;
    for (std::size_t o = 0; o < boxes.size(); ++o) {
        const Rect& box = boxes[o];
        const double w = sizes[o].w;
        const double h = sizes[o].h;
        const auto inside = [&](double x, double y) {
            return Rect{std::clamp(x, 0.0, std::max(0.0, width - w)),
                        std::clamp(y, 0.0, std::max(0.0, height - h)), w, h};
        };
        // Candidates, nearest first: the rows just above and below the box (its left then its
        // right corner), the columns beside it, then every place of a grid over the picture
        // by distance from the first.
        std::vector<Rect> candidates;
        const double left = box.x;
        const double right = box.x + box.w - w;
        const double step = h + kGap;
        for (int k = 0; k < 2; ++k) {
            const double above = box.y - h - kGap - k * step;
            const double below = box.y + box.h + kGap + k * step;
            for (const double y : {above, below}) {
                for (const double x : {left, right}) candidates.push_back(inside(x, y));
            }
        }
        for (int k = 0; k * step < box.h; ++k) {
            candidates.push_back(inside(box.x + box.w + kGap, box.y + k * step));
            candidates.push_back(inside(box.x - w - kGap, box.y + k * step));
        }
        const Rect anchor = candidates.front();
        std::vector<Rect> grid;
        for (double y = 0.0; y <= height - h; y += step) {
            for (double x = 0.0; x <= width - w; x += 4.0) grid.push_back({x, y, w, h});
        }
        const auto far = [&](const Rect& r) { return std::hypot(r.x - anchor.x, r.y - anchor.y); };
        std::stable_sort(grid.begin(), grid.end(),
                         [&](const Rect& a, const Rect& b) { return far(a) < far(b); });
        candidates.insert(candidates.end(), grid.begin(), grid.end());
        const auto overlap = [&](const Rect& r) {
            double area = 0.0;
            for (const Rect& p : placed) {
                const Rect grown{p.x - kGap / 2, p.y - kGap / 2, p.w + kGap, p.h + kGap};
                if (!r.Overlaps(grown)) continue;
                const double dx = std::min(r.x + r.w, grown.x + grown.w) - std::max(r.x, grown.x);
                const double dy = std::min(r.y + r.h, grown.y + grown.h) - std::max(r.y, grown.y);
                area += dx * dy;
            }
            return area;
        };
        Rect best = candidates.front();
        double best_overlap = std::numeric_limits<double>::infinity();
        for (const Rect& candidate : candidates) {
            const double area = overlap(candidate);
            if (area < best_overlap) {
                best = candidate;
                best_overlap = area;
                if (area == 0.0) break;
            }
        }
        placed.push_back(best);
    }
    return placed;
}

void RenderScene(const io::PointCloud& scene, const Segmentation& segmentation,
                 const std::vector<ObjectLabel>& labels, const std::filesystem::path& path) {
    std::vector<ObjectLabel> names = labels;
    if (names.empty()) {
        for (std::size_t o = 0; o < segmentation.objects.size(); ++o) {
            names.push_back({std::to_string(o), false});
        }
    }
    if (names.size() != segmentation.objects.size()) {
        throw InvalidArgument(path.string() + ": " + std::to_string(names.size()) + " labels for " +
                              std::to_string(segmentation.objects.size()) + " objects");
    }
    const bool camera = scene.organized() && scene.width > 0 && scene.height > 0 &&
                        scene.width <= 16384 && scene.height <= 16384 &&
                        scene.pixel.size() == scene.size();
    if (camera) {
        RenderCameraImage(scene, segmentation, names, path);
    } else {
        RenderTopView(scene, segmentation, names, path);
    }
}

}  // namespace oe3d::scene
