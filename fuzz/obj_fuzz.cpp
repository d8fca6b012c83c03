// libFuzzer target: ParseObj on an OBJ and the MTL files and textures it may name, all chosen by
// the fuzzer (obj_input.h); any other resource throws IoError. It must return a mesh that keeps
// the TriangleMesh contract or throw an oe3d::Error; anything else (a crash, a sanitizer report,
// another exception, a huge allocation) is a bug.
#include <cstddef>
#include <cstdint>

#include "mesh_contract.h"
#include "obj_input.h"
#include "oe3d/core/error.h"
#include "oe3d/io/obj.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const oe3d::fuzz::ObjInput input = oe3d::fuzz::SplitObjInput({data, size});
    try {
        oe3d::fuzz::CheckMeshContract(oe3d::io::ParseObj(input.obj, "fuzz.obj", input.Reader()));
    } catch (const oe3d::Error&) {
    }
    return 0;
}
