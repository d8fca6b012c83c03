#include "oe3d/scene/render.h"

#include <gtest/gtest.h>

#include <vector>

#include "oe3d/core/error.h"

namespace oe3d::scene {
namespace {

void ExpectApartAndInside(const std::vector<Rect>& places, const std::vector<Rect>& sizes,
                          int width, int height) {
    ASSERT_EQ(places.size(), sizes.size());
    for (std::size_t i = 0; i < places.size(); ++i) {
        SCOPED_TRACE(i);
        EXPECT_EQ(places[i].w, sizes[i].w);
        EXPECT_EQ(places[i].h, sizes[i].h);
        EXPECT_GE(places[i].x, 0.0);
        EXPECT_GE(places[i].y, 0.0);
        EXPECT_LE(places[i].x + places[i].w, width);
        EXPECT_LE(places[i].y + places[i].h, height);
        for (std::size_t j = 0; j < i; ++j) EXPECT_FALSE(places[i].Overlaps(places[j])) << j;
    }
}

TEST(PlaceLabels, FirstLabelGoesAboveItsBox) {
    const auto places = PlaceLabels({{100, 100, 50, 40}}, {{0, 0, 80, 17}}, 640, 480);
    ASSERT_EQ(places.size(), 1u);
    EXPECT_EQ(places[0].x, 100.0);
    EXPECT_LT(places[0].y + places[0].h, 100.0);
}

// Boxes sharing a corner (the labels drawn at each box's top-left corner overlapped) and a
// cluster in the picture's top-right corner (labels pushed inside overlapped too).
TEST(PlaceLabels, NeighboursDoNotOverlapAndStayInside) {
    const std::vector<Rect> boxes = {{88, 219, 100, 53}, {88, 246, 100, 48}, {90, 221, 60, 30},
                                     {498, 39, 118, 12}, {534, 47, 82, 45},  {514, 34, 102, 10},
                                     {600, 0, 40, 20},   {0, 460, 30, 20},   {290, 36, 21, 24},
                                     {278, 20, 32, 19},  {246, 55, 64, 32}};
    std::vector<Rect> sizes;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
        sizes.push_back({0, 0, 70.0 + 10.0 * static_cast<double>(i % 4), 17});
    }
    ExpectApartAndInside(PlaceLabels(boxes, sizes, 640, 480), sizes, 640, 480);
    // Forty labels on one box still fit in the picture without overlapping.
    const std::vector<Rect> same(40, Rect{300, 200, 40, 40});
    const std::vector<Rect> label(40, Rect{0, 0, 120, 17});
    ExpectApartAndInside(PlaceLabels(same, label, 640, 480), label, 640, 480);
}

TEST(PlaceLabels, MoreLabelsThanRoomStillInsideAndSizesMustMatch) {
    const std::vector<Rect> boxes(30, Rect{10, 10, 20, 20});
    const std::vector<Rect> sizes(30, Rect{0, 0, 60, 17});
    const auto places = PlaceLabels(boxes, sizes, 64, 64);
    ASSERT_EQ(places.size(), 30u);
    for (const auto& p : places) {
        EXPECT_GE(p.x, 0.0);
        EXPECT_GE(p.y, 0.0);
        EXPECT_LE(p.x + p.w, 64.0);
        EXPECT_LE(p.y + p.h, 64.0);
    }
    EXPECT_THROW(PlaceLabels(boxes, {}, 64, 64), InvalidArgument);
}

}  // namespace
}  // namespace oe3d::scene
