// libFuzzer target: ParsePly and ParsePlyMesh on arbitrary bytes must return a cloud (a mesh
// keeping the TriangleMesh contract) or throw an oe3d::Error; anything else (a crash, a sanitizer
// report, another exception, a huge allocation) is a bug.
#include <cstddef>
#include <cstdint>

#include "mesh_contract.h"
#include "oe3d/core/error.h"
#include "oe3d/io/ply.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const oe3d::io::PointCloud cloud = oe3d::io::ParsePly({data, size}, "fuzz.ply");
        // The data contract: every per-point array is empty or as long as the points.
        for (const std::size_t n : {cloud.colours.size(), cloud.normals.size(), cloud.labels.size(),
                                    cloud.image_coords.size()}) {
            if (n != 0 && n != cloud.size()) __builtin_trap();
        }
        for (const auto& point : cloud.points) {
            if (!point.allFinite()) __builtin_trap();
        }
    } catch (const oe3d::Error&) {
    }
    try {
        oe3d::fuzz::CheckMeshContract(oe3d::io::ParsePlyMesh({data, size}, "fuzz.ply"));
    } catch (const oe3d::Error&) {
    }
    return 0;
}
