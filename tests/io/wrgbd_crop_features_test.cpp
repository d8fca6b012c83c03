// A Washington RGB-D crop view and the same view converted to PCD give the same spin images:
// the crop reader hands the feature pipeline exactly what a PCD of the view would. Two
// conversions: binary PCD in the camera frame, and ascii PCD in the dataset's own PCD frame and
// fields (x y z rgb imX imY, y forward), as its PCD distribution is written.
#include <gtest/gtest.h>

#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/io/pcd.h"
#include "oe3d/io/wrgbd_crop.h"
#include "test_data.h"

namespace oe3d::io {
namespace {

namespace fs = std::filesystem;

void ExpectSameFeatures(const features::ViewFeatures& a, const features::ViewFeatures& b) {
    ASSERT_GT(a.spin_images.rows(), 0);
    EXPECT_EQ(a.keypoints, b.keypoints);
    EXPECT_EQ(a.spin_images, b.spin_images);
    EXPECT_EQ(a.colour, b.colour);
}

TEST(WrgbdCropFeatures, SameSpinImagesAsThePcdOfTheView) {
    const Dataset dataset = LoadDataset(OE3D_DATA_OR_SKIP("fixtures/wrgbd_crops"));
    testing::TempDir dir;
    const features::FeatureParams params;
    WrgbdCropParams pcd_frame;
    pcd_frame.frame = CropFrame::kWrgbdPcd;
    for (const auto& view : dataset.views) {
        SCOPED_TRACE(view.relative);
        const PointCloud crop = LoadCloud(view.path);
        const fs::path binary = dir / "binary.pcd";
        SavePcd(binary, crop, PcdEncoding::kBinary);
        ExpectSameFeatures(features::ExtractFeatures(crop, params),
                           features::ExtractFeatures(LoadCloud(binary), params));

        PointCloud washington = LoadWrgbdCrop(view.path, pcd_frame);
        washington.pixel.clear();  // the dataset's PCD files are unorganized lists
        washington.width = static_cast<int>(washington.size());
        washington.height = 1;
        const fs::path ascii = dir / "ascii.pcd";
        SavePcd(ascii, washington, PcdEncoding::kAscii);
        const PointCloud back = LoadCloud(ascii);
        EXPECT_EQ(back.image_coords, washington.image_coords);
        ExpectSameFeatures(features::ExtractFeatures(washington, params),
                           features::ExtractFeatures(back, params));
    }
}

}  // namespace
}  // namespace oe3d::io
