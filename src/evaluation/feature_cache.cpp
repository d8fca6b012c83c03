#include "oe3d/evaluation/feature_cache.h"

#include <unistd.h>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <system_error>

#include "oe3d/core/bytes.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/features/esf.h"
#include "oe3d/io/cloud_file.h"

namespace oe3d::evaluation {

namespace {

std::uint64_t Fnv1a(std::span<const std::uint8_t> bytes, std::uint64_t basis) {
    std::uint64_t hash = basis;
    for (const auto b : bytes) {
        hash ^= b;
        hash *= 0x100000001b3ULL;
    }
    return hash;
}

std::string Hex(std::uint64_t value) {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
    return text;
}

std::span<const std::uint8_t> AsBytes(const std::string& text) {
    return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

}  // namespace

std::string ViewContentHash(const std::filesystem::path& view) {
    // A .pcd or .ply view, or a file of another kind a custom ComputeFeatures reads: its bytes.
    if (!io::IsCloudFile(view)) return ContentHash(ReadFileBytes(view));
    const auto inputs = io::CloudInputs(view);
    if (inputs.size() == 1) return ContentHash(ReadFileBytes(inputs[0]));
    // A crop view: the hashes of its files (depth, colour, loc, mask) in their fixed order.
    std::string hashes;
    for (const auto& input : inputs) hashes += ContentHash(ReadFileBytes(input)) + "\n";
    return ContentHash(AsBytes(hashes));
}

std::filesystem::path DefaultCacheDir() {
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
        return std::filesystem::path(xdg) / "oe3d" / "features";
    }
    if (const char* home = std::getenv("HOME"); home && *home) {
        return std::filesystem::path(home) / ".cache" / "oe3d" / "features";
    }
    throw IoError("feature cache: neither XDG_CACHE_HOME nor HOME is set (use --cache DIR)");
}

std::string ContentHash(std::span<const std::uint8_t> bytes) {
    // The standard offset basis, and a second basis for an independent 64 bits.
    return Hex(Fnv1a(bytes, 0xcbf29ce484222325ULL)) + Hex(Fnv1a(bytes, 0x84222325cbf29ce4ULL));
}

std::vector<std::uint8_t> ReadFileBytes(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw IoError(file.string() + ": cannot open for reading");
    // One read of the size the file has (the evaluations read a cache entry per view they
    // show), then whatever it grew by meanwhile.
    std::vector<std::uint8_t> bytes;
    in.seekg(0, std::ios::end);
    const auto size = in.tellg();
    in.seekg(0, std::ios::beg);
    if (size > 0 && in) {
        bytes.resize(static_cast<std::size_t>(size));
        in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
        bytes.resize(static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad()) throw IoError(file.string() + ": read failed");
    in.clear();
    bytes.insert(bytes.end(), std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) throw IoError(file.string() + ": read failed");
    return bytes;
}

void WriteFileAtomically(const std::filesystem::path& file, std::span<const std::uint8_t> bytes) {
    static std::atomic<std::uint64_t> counter{0};
    auto temp = file;
    temp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError(temp.string() + ": cannot open for writing");
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
        out.flush();
        if (!out) {
            std::error_code ignored;
            std::filesystem::remove(temp, ignored);
            throw IoError(temp.string() + ": write failed");
        }
    }
    std::error_code error;
    std::filesystem::rename(temp, file, error);
    if (error) {
        std::error_code ignored;
        std::filesystem::remove(temp, ignored);
        throw IoError(file.string() +
                      ": cannot rename the finished file into place: " + error.message());
    }
}

FeatureCache::FeatureCache(std::filesystem::path dir, std::string params_key)
    : dir_(std::move(dir)), params_key_(std::move(params_key)) {
    std::error_code error;
    std::filesystem::create_directories(dir_, error);
    if (error)
        throw IoError(dir_.string() + ": cannot create the cache folder: " + error.message());
}

std::filesystem::path FeatureCache::EntryPath(const std::string& content_hash) const {
    std::string key = "v";
    key += std::to_string(kFeatureCacheVersion);
    key += '\n';
    key += params_key_;
    key += '\n';
    key += content_hash;
    return dir_ / (ContentHash(AsBytes(key)) + ".oe3f");
}

std::optional<features::ViewFeatures> FeatureCache::Load(const std::string& content_hash) const {
    const auto path = EntryPath(content_hash);
    std::error_code error;
    if (!std::filesystem::exists(path, error)) return std::nullopt;
    try {
        const auto bytes = ReadFileBytes(path);
        ByteReader in(bytes, path.string());
        in.ExpectHeader("OE3F", kFeatureCacheVersion);
        if (in.GetString() != params_key_ || in.GetString() != content_hash) return std::nullopt;
        features::ViewFeatures features;
        features.keypoints = in.GetMatrix();
        features.spin_images = in.GetMatrix();
        features.colour = in.GetVector();
        features.esf = in.GetVector();  // empty unless the key has ESF on
        features.radius = in.Get<float>();
        in.ExpectEnd();
        if (!features::RadiusStorable(features.radius)) return std::nullopt;
        if (features.keypoints.rows() != features.spin_images.rows()) return std::nullopt;
        // A key with ESF on must come with the bins (an entry without them is recomputed).
        const bool wants_esf = params_key_.find(";esf=") != std::string::npos;
        if (wants_esf != (features.esf.size() == features::kEsfBins)) return std::nullopt;
        return features;
    } catch (const Error&) {
        return std::nullopt;
    }
}

void FeatureCache::Store(const std::string& content_hash,
                         const features::ViewFeatures& features) const {
    ByteWriter out;
    out.Header("OE3F", kFeatureCacheVersion);
    out.PutString(params_key_);
    out.PutString(content_hash);
    out.PutMatrix(features.keypoints);
    out.PutMatrix(features.spin_images);
    out.PutVector(features.colour);
    out.PutVector(features.esf);
    out.Put<float>(features.radius);
    WriteFileAtomically(EntryPath(content_hash), out.bytes());
}

void VisitFeatures(std::span<const std::filesystem::path> files,
                   const features::FeatureParams& params, const std::filesystem::path& cache_dir,
                   int threads, const ComputeFeatures& compute, const FeaturesVisitor& visit,
                   CacheStats* stats) {
    params.Validate();
    std::optional<FeatureCache> cache;
    if (!cache_dir.empty()) cache.emplace(cache_dir, params.Key());
    std::atomic<int> hits{0}, computed{0}, corrupt{0};
    ParallelForDynamic(files.size(), threads, [&](std::size_t i) {
        if (!cache) {
            auto features = compute(files[i]);
            ++computed;
            visit(i, std::string(), std::move(features));
            return;
        }
        const auto hash = ViewContentHash(files[i]);
        if (auto cached = cache->Load(hash)) {
            ++hits;
            visit(i, hash, std::move(*cached));
            return;
        }
        std::error_code error;
        if (std::filesystem::exists(cache->EntryPath(hash), error)) ++corrupt;
        auto features = compute(files[i]);
        cache->Store(hash, features);
        ++computed;
        visit(i, hash, std::move(features));
    });
    if (stats) {
        stats->hits = hits;
        stats->computed = computed;
        stats->corrupt = corrupt;
    }
}

std::vector<features::ViewFeatures> LoadFeatures(std::span<const std::filesystem::path> files,
                                                 const features::FeatureParams& params,
                                                 const std::filesystem::path& cache_dir,
                                                 int threads, const ComputeFeatures& compute,
                                                 CacheStats* stats) {
    std::vector<features::ViewFeatures> result(files.size());
    VisitFeatures(
        files, params, cache_dir, threads, compute,
        [&](std::size_t i, const std::string&, features::ViewFeatures&& features) {
            result[i] = std::move(features);
        },
        stats);
    return result;
}

}  // namespace oe3d::evaluation
