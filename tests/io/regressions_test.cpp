// Replays the inputs the fuzzers (fuzz/, scripts/fuzz) found crashing, kept in
// tests/io/regressions/<format>/, and the fuzzers' seed corpus: each must load or throw an
// oe3d::Error, and a loaded cloud or mesh must keep the PointCloud or TriangleMesh data contract.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "obj_input.h"
#include "oe3d/core/error.h"
#include "oe3d/io/obj.h"
#include "oe3d/io/pcd.h"
#include "oe3d/io/ply.h"
#include "oe3d/io/wrgbd_crop.h"
#include "test_data.h"
#include "wrgbd_crop_input.h"

namespace oe3d::io {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> ReadAll(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void ExpectContract(const PointCloud& cloud) {
    for (const std::size_t n : {cloud.colours.size(), cloud.normals.size(), cloud.labels.size(),
                                cloud.image_coords.size()}) {
        EXPECT_TRUE(n == 0 || n == cloud.size());
    }
    if (cloud.organized()) {
        EXPECT_EQ(cloud.pixel.size(), cloud.size());
    }
    for (const auto& point : cloud.points) EXPECT_TRUE(point.allFinite());
}

void ExpectContract(const TriangleMesh& mesh) {
    EXPECT_FALSE(mesh.empty());
    for (const auto& vertex : mesh.vertices) EXPECT_TRUE(vertex.allFinite());
    for (const auto& face : mesh.faces) {
        for (const auto index : face) EXPECT_LT(index, mesh.vertices.size());
    }
    EXPECT_TRUE(mesh.face_colours.empty() || mesh.face_colours.size() == mesh.faces.size());
    EXPECT_EQ(mesh.face_uvs.size(), mesh.face_textures.size());
    EXPECT_TRUE(mesh.face_uvs.empty() || mesh.face_uvs.size() == mesh.faces.size());
    for (const auto texture : mesh.face_textures) {
        EXPECT_TRUE(texture >= -1 && texture < static_cast<int>(mesh.textures.size()));
    }
}

// Returns how many files were replayed; `must_load` for the seed corpus.
int Replay(const fs::path& folder, bool pcd, bool must_load) {
    int files = 0;
    if (!fs::is_directory(folder)) return 0;
    for (const auto& entry : fs::directory_iterator(folder)) {
        if (!entry.is_regular_file()) continue;
        SCOPED_TRACE(entry.path().string());
        const auto bytes = ReadAll(entry.path());
        ++files;
        try {
            ExpectContract(pcd ? ParsePcd(bytes, entry.path().string())
                               : ParsePly(bytes, entry.path().string()));
        } catch (const Error& error) {
            if (must_load) ADD_FAILURE() << error.what();
            EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos);
        }
        if (pcd) continue;
        try {  // a PLY file as a mesh (the seeds of clouds have no faces)
            ExpectContract(ParsePlyMesh(bytes, entry.path().string()));
        } catch (const Error& error) {
            EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos);
        }
    }
    return files;
}

// OBJ inputs (fuzz/obj_input.h): each must load or throw an oe3d::Error.
int ReplayObj(const fs::path& folder, bool must_load) {
    int files = 0;
    if (!fs::is_directory(folder)) return 0;
    for (const auto& entry : fs::directory_iterator(folder)) {
        if (!entry.is_regular_file()) continue;
        SCOPED_TRACE(entry.path().string());
        const auto bytes = ReadAll(entry.path());
        const auto input = fuzz::SplitObjInput(bytes);
        ++files;
        try {
            ExpectContract(ParseObj(input.obj, entry.path().string(), input.Reader()));
        } catch (const Error& error) {
            if (must_load) ADD_FAILURE() << error.what();
            EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos);
        }
    }
    return files;
}

TEST(FuzzRegressions, ObjInputsLoadOrFailCleanly) {
    ReplayObj(fs::path(OE3D_IO_REGRESSIONS_DIR) / "obj", false);
}

TEST(FuzzRegressions, ObjInputLayoutRoundTrips) {
    const std::vector<std::uint8_t> mtl = {'K', 'd', '\n', 0, 255};
    const auto joined = fuzz::JoinObjInput("v 0 0 0\n", {{"a.mtl", mtl}, {"b c.png", {}}});
    const auto input = fuzz::SplitObjInput(joined);
    EXPECT_EQ(std::string(input.obj.begin(), input.obj.end()), "v 0 0 0\n");
    ASSERT_EQ(input.resources.size(), 2u);
    EXPECT_EQ(input.Reader()("a.mtl"), mtl);
    EXPECT_TRUE(input.Reader()("b c.png").empty());
    EXPECT_THROW(input.Reader()("d.mtl"), IoError);
}

TEST(FuzzRegressions, CrashInputsNowLoadOrFailCleanly) {
    const fs::path dir = OE3D_IO_REGRESSIONS_DIR;
    EXPECT_GE(Replay(dir / "pcd", true, false), 2);
    EXPECT_GE(Replay(dir / "ply", false, false), 1);
}

// Crop inputs (fuzz/wrgbd_crop_input.h): each must load or throw an oe3d::Error.
int ReplayCrops(const fs::path& folder) {
    int files = 0;
    if (!fs::is_directory(folder)) return 0;
    for (const auto& entry : fs::directory_iterator(folder)) {
        if (!entry.is_regular_file()) continue;
        SCOPED_TRACE(entry.path().string());
        const auto bytes = ReadAll(entry.path());
        const auto input = fuzz::SplitCropInput(bytes);
        ++files;
        try {
            const PointCloud cloud = ParseWrgbdCrop(input.bytes, input.params);
            ExpectContract(cloud);
            EXPECT_FALSE(cloud.empty());
        } catch (const Error& error) {
            EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos);
        }
    }
    return files;
}

TEST(FuzzRegressions, CropInputsLoadOrFailCleanly) {
    ReplayCrops(fs::path(OE3D_IO_REGRESSIONS_DIR) / "wrgbd_crop");  // none found so far
}

// The fuzzer's input layout carries a real view intact: the same cloud as from its files.
TEST(FuzzRegressions, CropInputLayoutRoundTrips) {
    const fs::path depth =
        OE3D_DATA_OR_SKIP("fixtures/wrgbd_crops/spray/spray_3/spray_3_2_30_depthcrop.png");
    const WrgbdCropFiles files = WrgbdCropFilesOf(depth);
    const auto d = ReadAll(files.depth), c = ReadAll(files.colour), l = ReadAll(files.loc);
    const auto joined = fuzz::JoinCropInput(0, l, d, c, {});
    const auto input = fuzz::SplitCropInput(joined);
    EXPECT_FALSE(input.bytes.mask.has_value());
    EXPECT_EQ(ParseWrgbdCrop(input.bytes, input.params).points, LoadWrgbdCrop(depth).points);
    const auto banded = fuzz::SplitCropInput(fuzz::JoinCropInput(1, l, d, c, {}));
    EXPECT_EQ(banded.params.depth_band, 0.15f);
    // Cut anywhere, the input still loads or fails cleanly.
    for (std::size_t cut = 0; cut < joined.size(); cut += 97) {
        const auto part = fuzz::SplitCropInput(std::span(joined).first(cut));
        try {
            ExpectContract(ParseWrgbdCrop(part.bytes, part.params));
        } catch (const Error&) {
        }
    }
}

TEST(FuzzRegressions, SeedCorpusLoads) {
    const fs::path dir = OE3D_IO_FUZZ_CORPUS_DIR;
    EXPECT_GE(Replay(dir / "pcd", true, true), 6);
    EXPECT_GE(Replay(dir / "ply", false, true), 3);
    EXPECT_GE(ReplayObj(dir / "obj", true), 9);
}

}  // namespace
}  // namespace oe3d::io
