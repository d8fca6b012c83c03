// Reading meshes (io/obj.h, io/ply.h), one thread; bytes/s counts the OBJ or PLY bytes only.
//   BM_ParseObjGrid/<side>     a side x side grid of textured quads (v/vt/vn corners, 6
//                              decimals), in memory, without materials: the OBJ text parser
//   BM_ParsePlyMeshGrid/<side> the same grid as a binary little-endian PLY (quads, uchar/int)
//   BM_ObjModels/stub_textures every OBJ under $OE3D_MESH_DIR, its MTL files from memory and a
//                              1 x 1 PNG for every texture: OBJ + MTL parsing
//   BM_ObjModels/textures      the same with the real textures, decoded (PNG, JPEG)
//   BM_ObjModels/files         LoadObj on each file: reading, parsing, decoding
// The model benchmarks skip when OE3D_MESH_DIR is not set; experiments/mesh_models.sh extracts
// Debian's Sweet Home 3D furniture models and runs them. Models that fail to load are counted
// (counter `failed`; with stubbed textures a missing texture is no failure) and LoadObj's
// message for each is printed once on stderr ("failed: <message>").
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/io/obj.h"
#include "oe3d/io/ply.h"
#include "png_writer.h"

namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> ReadAll(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw oe3d::IoError(path.string() + ": no such file");
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string GridObj(int side) {
    std::string out;
    char line[160];
    for (int y = 0; y <= side; ++y) {
        for (int x = 0; x <= side; ++x) {
            std::snprintf(line, sizeof(line), "v %.6f %.6f %.6f\n", x * 0.01, y * 0.01,
                          0.001 * ((x * 7 + y * 13) % 17));
            out += line;
            std::snprintf(line, sizeof(line), "vt %.6f %.6f\n", x / double(side), y / double(side));
            out += line;
        }
    }
    out += "vn 0 0 1\n";
    for (int y = 0; y < side; ++y) {
        for (int x = 0; x < side; ++x) {
            const int a = y * (side + 1) + x + 1, b = a + 1, c = a + side + 2, d = a + side + 1;
            std::snprintf(line, sizeof(line), "f %d/%d/1 %d/%d/1 %d/%d/1 %d/%d/1\n", a, a, b, b, c,
                          c, d, d);
            out += line;
        }
    }
    return out;
}

void BM_ParseObjGrid(benchmark::State& state) {
    const std::string text = GridObj(static_cast<int>(state.range(0)));
    const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()),
                                              text.size());
    const oe3d::io::ResourceReader none = [](const std::string& r) -> std::vector<std::uint8_t> {
        throw oe3d::IoError(r + ": no such file");
    };
    std::size_t faces = 0;
    for (auto _ : state) {
        const auto mesh = oe3d::io::ParseObj(bytes, "grid.obj", none);
        faces = mesh.faces.size();
        benchmark::DoNotOptimize(mesh.faces.data());
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
    state.counters["triangles"] = static_cast<double>(faces);
    state.counters["MB"] = static_cast<double>(text.size()) / 1e6;
}
BENCHMARK(BM_ParseObjGrid)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);

void BM_ParsePlyMeshGrid(benchmark::State& state) {
    const int side = static_cast<int>(state.range(0));
    const int n = (side + 1) * (side + 1);
    std::string text = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
                       "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                       std::to_string(side * side) +
                       "\nproperty list uchar int vertex_indices\nend_header\n";
    auto put = [&text](const auto value) {
        text.append(reinterpret_cast<const char*>(&value), sizeof(value));
    };
    for (int y = 0; y <= side; ++y) {
        for (int x = 0; x <= side; ++x) {
            put(0.01f * static_cast<float>(x));
            put(0.01f * static_cast<float>(y));
            put(0.001f * static_cast<float>((x * 7 + y * 13) % 17));
        }
    }
    for (int y = 0; y < side; ++y) {
        for (int x = 0; x < side; ++x) {
            const int a = y * (side + 1) + x;
            put(std::uint8_t{4});
            for (const int i : {a, a + 1, a + side + 2, a + side + 1}) put(std::int32_t{i});
        }
    }
    const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()),
                                              text.size());
    for (auto _ : state) {
        const auto mesh = oe3d::io::ParsePlyMesh(bytes, "grid.ply");
        benchmark::DoNotOptimize(mesh.faces.data());
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
    state.counters["MB"] = static_cast<double>(text.size()) / 1e6;
}
BENCHMARK(BM_ParsePlyMeshGrid)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond);

std::vector<fs::path> Models() {
    static const std::vector<fs::path> models = [] {
        std::vector<fs::path> found;
        const char* dir = std::getenv("OE3D_MESH_DIR");
        if (dir == nullptr || !fs::is_directory(dir)) return found;
        for (const auto& entry : fs::recursive_directory_iterator(dir)) {
            std::string extension = entry.path().extension().string();
            if (entry.is_regular_file() && (extension == ".obj" || extension == ".OBJ")) {
                found.push_back(entry.path());
            }
        }
        std::sort(found.begin(), found.end());
        return found;
    }();
    return models;
}

enum class Mode { kStubTextures, kTextures, kFiles };

void BM_ObjModels(benchmark::State& state, Mode mode) {
    const std::vector<fs::path> models = Models();
    if (models.empty()) {
        state.SkipWithError(
            "OE3D_MESH_DIR is not set or holds no .obj (experiments/mesh_models.sh)");
        return;
    }
    static const std::vector<std::uint8_t> tiny_png =
        oe3d::testing::EncodePng(1, 1, 3, 8, std::vector<std::uint16_t>{128, 128, 128});
    static std::set<fs::path> reported;
    double bytes = 0.0, triangles = 0.0;
    int failed = 0;
    for (auto _ : state) {
        bytes = triangles = 0.0;
        failed = 0;
        for (const fs::path& model : models) {
            state.PauseTiming();
            const std::vector<std::uint8_t> obj = ReadAll(model);
            // The model's folder in memory: the files its parse asks for, read ahead.
            std::map<std::string, std::vector<std::uint8_t>> files;
            const oe3d::io::ResourceReader from_memory = [&](const std::string& relative) {
                const auto found = files.find(relative);
                if (found != files.end()) return found->second;
                throw oe3d::IoError(relative + ": no such file");
            };
            if (mode != Mode::kFiles) {
                const oe3d::io::ResourceReader collect = [&](const std::string& relative) {
                    const fs::path path = model.parent_path() / relative;
                    std::string extension = path.extension().string();
                    const bool stub =
                        mode == Mode::kStubTextures && extension != ".mtl" && extension != ".MTL";
                    auto data = stub ? tiny_png : ReadAll(path);
                    files[relative] = data;
                    return data;
                };
                try {
                    oe3d::io::ParseObj(obj, model.string(), collect);
                } catch (const oe3d::Error&) {
                }
            }
            state.ResumeTiming();
            try {
                const auto mesh = mode == Mode::kFiles
                                      ? oe3d::io::LoadObj(model)
                                      : oe3d::io::ParseObj(obj, model.string(), from_memory);
                bytes += static_cast<double>(obj.size());
                triangles += static_cast<double>(mesh.faces.size());
            } catch (const oe3d::Error& error) {
                ++failed;
                if (mode == Mode::kFiles && reported.insert(model).second) {
                    std::fprintf(stderr, "failed: %s\n", error.what());
                }
            }
        }
    }
    state.SetBytesProcessed(
        static_cast<std::int64_t>(static_cast<double>(state.iterations()) * bytes));
    state.counters["models"] = static_cast<double>(models.size());
    state.counters["failed"] = failed;
    state.counters["triangles"] = triangles;
    state.counters["MB"] = bytes / 1e6;
}
BENCHMARK_CAPTURE(BM_ObjModels, stub_textures, Mode::kStubTextures)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_ObjModels, textures, Mode::kTextures)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_ObjModels, files, Mode::kFiles)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
