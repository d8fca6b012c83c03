#include "oe3d/io/obj.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include "file_bytes.h"
#include "oe3d/core/error.h"
#include "texture_image.h"

namespace oe3d::io {
namespace {

constexpr std::size_t kMaxElements = std::size_t{1} << 26;  // vertices, texture coordinates, faces
constexpr std::array<std::uint8_t, 3> kDefaultGrey = {128, 128, 128};
constexpr std::size_t kNameLimit = 120;  // characters of a file or material name in messages

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string Quoted(std::string_view text) {
    std::string quoted(1, '\'');
    quoted += detail::Printable(text, kNameLimit);
    quoted += '\'';
    return quoted;
}

// The logical lines of a text: a line ending in a backslash continues on the next (the backslash
// becomes a blank), a CR before the LF is dropped.
class LineReader {
  public:
    explicit LineReader(std::string_view text) : text_(text) {}

    // The next line, or false at the end of the text.
    bool Next(std::string_view& line) {
        if (position_ >= text_.size()) return false;
        number_ = physical_ + 1;
        line = Physical();
        if (line.empty() || line.back() != '\\') return true;
        joined_.assign(line.data(), line.size() - 1);
        joined_ += ' ';
        while (position_ < text_.size()) {
            const std::string_view next = Physical();
            if (next.empty() || next.back() != '\\') {
                joined_.append(next);
                break;
            }
            joined_.append(next.data(), next.size() - 1);
            joined_ += ' ';
        }
        line = joined_;
        return true;
    }

    // The (first physical) line number of the last line Next gave.
    std::size_t number() const { return number_; }

  private:
    std::string_view Physical() {
        const char* start = text_.data() + position_;
        const void* newline = std::memchr(start, '\n', text_.size() - position_);
        const std::size_t end =
            newline != nullptr
                ? static_cast<std::size_t>(static_cast<const char*>(newline) - text_.data())
                : text_.size();
        std::string_view line = text_.substr(position_, end - position_);
        position_ = end + 1;
        ++physical_;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        return line;
    }

    std::string_view text_;
    std::size_t position_ = 0;
    std::size_t physical_ = 0;
    std::size_t number_ = 0;
    std::string joined_;
};

// Blank-separated tokens of one line; a token starting with '#' starts a comment.
class Tokens {
  public:
    explicit Tokens(std::string_view line) : at_(line.data()), end_(line.data() + line.size()) {}

    // The next token, or an empty view at the end of the statement.
    std::string_view Next() {
        while (at_ < end_ && IsBlank(*at_)) ++at_;
        if (at_ == end_ || *at_ == '#') {
            at_ = end_;
            return {};
        }
        const char* start = at_;
        while (at_ < end_ && !IsBlank(*at_)) ++at_;
        return {start, static_cast<std::size_t>(at_ - start)};
    }

    // Everything left of the statement, blanks trimmed: a file or material name, which may hold
    // blanks (and a '#' inside a word).
    std::string_view Rest() {
        while (at_ < end_ && IsBlank(*at_)) ++at_;
        const char* start = at_;
        const char* stop = start;
        for (const char* p = start; p < end_; ++p) {
            if (*p == '#' && (p == start || IsBlank(p[-1]))) break;
            if (!IsBlank(*p)) stop = p + 1;
        }
        at_ = end_;
        return {start, static_cast<std::size_t>(stop - start)};
    }

  private:
    const char* at_;
    const char* end_;
};

// A whole-token real number; strtod's result where from_chars finds it out of range (so that an
// underflow reads as 0 and an overflow as infinity, both then judged by the caller).
bool ParseReal(std::string_view token, double& value) {
    const char* first = token.data();
    const char* last = first + token.size();
    if (first != last && *first == '+') ++first;
    if (first == last || *first == '+' || (*first == '-' && token.front() == '+')) return false;
    const auto [end, error] = std::from_chars(first, last, value);
    if (error == std::errc::result_out_of_range && end == last) {
        const auto parsed = detail::ParseDouble(token);
        if (!parsed) return false;
        value = *parsed;
        return true;
    }
    return error == std::errc() && end == last;
}

// A signed integer starting at `at`; advances past it.
bool ParseIndex(const char*& at, const char* end, std::int64_t& value) {
    if (at != end && *at == '+') {
        ++at;
        if (at != end && *at == '-') return false;
    }
    const auto [stop, error] = std::from_chars(at, end, value);
    if (error != std::errc()) return false;
    at = stop;
    return true;
}

std::string ResourceName(std::string_view written) {
    std::string name(written);
    std::replace(name.begin(), name.end(), '\\', '/');  // paths written on Windows
    return name;
}

struct Material {
    std::array<std::uint8_t, 3> colour = kDefaultGrey;
    std::string texture;  // map_Kd's file (empty: none)
    std::string library;  // the MTL that defines the texture, and the line, for messages
    std::size_t line = 0;
    std::int32_t loaded = -2;  // index in TriangleMesh::textures; -1 none; -2 not read yet
};

// Options of map_Kd and the number of values each takes (a range for -o, -s, -t).
struct MapOption {
    std::string_view name;
    int least;
    int most;
};
constexpr MapOption kMapOptions[] = {
    {"-blendu", 1, 1}, {"-blendv", 1, 1},  {"-bm", 1, 1},   {"-boost", 1, 1}, {"-cc", 1, 1},
    {"-clamp", 1, 1},  {"-imfchan", 1, 1}, {"-mm", 2, 2},   {"-o", 1, 3},     {"-s", 1, 3},
    {"-t", 1, 3},      {"-texres", 1, 1},  {"-type", 1, 1},
};

class ObjParser {
  public:
    ObjParser(std::span<const std::uint8_t> bytes, const std::string& name,
              const ResourceReader& resources)
        : text_(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
          name_(name),
          resources_(resources) {}

    TriangleMesh Parse();

  private:
    [[noreturn]] void Fail(const std::string& problem) const {
        throw FormatError(name_ + ":" + std::to_string(line_) + ": " + problem);
    }
    // An error in an MTL file: "<obj>: <mtl>:<line>: <problem>" (`where` holds the first part).
    [[noreturn]] static void FailIn(const std::string& where, std::size_t line,
                                    const std::string& problem) {
        throw FormatError(where + std::to_string(line) + ": " + problem);
    }
    double Real(std::string_view token, const char* what) const;
    void ReadVertex(Tokens& tokens);
    void ReadTextureCoordinate(Tokens& tokens);
    void ReadFace(Tokens& tokens);
    // The largest index beyond those defined so far, and its line.
    struct Forward {
        const char* what;
        std::int64_t largest = 0;
        std::size_t line = 0;
    };
    // The 0-based index of a face corner's 1-based (or negative, relative) `index` among
    // `count` defined so far.
    std::uint32_t Resolve(std::int64_t index, std::size_t count, Forward& forward);
    void CheckForward(const Forward& forward, std::size_t count);
    void ReadLibraries(Tokens& tokens);
    void ReadLibrary(const std::string& library);
    void UseMaterial(std::string_view name);
    std::int32_t TextureOf(Material& material);
    void Finish();

    std::string_view text_;
    const std::string& name_;
    const ResourceReader& resources_;
    std::size_t line_ = 0;

    TriangleMesh mesh_;
    std::vector<Eigen::Vector2f> uvs_;
    std::vector<std::array<std::int32_t, 3>> face_uvs_;  // indices in uvs_, -1 when none
    std::vector<std::int32_t> face_material_;            // indices in used_, -1 when none
    bool any_uvs_ = false;
    Forward forward_vertex_{"vertex"};
    Forward forward_uv_{"texture"};

    std::vector<Material> materials_;
    std::unordered_map<std::string, std::size_t> material_index_;
    std::unordered_set<std::string> libraries_;
    // The material names `usemtl` gives, in order of first use, with that line; resolved at the
    // end so that an `mtllib` may come after a `usemtl`.
    std::vector<std::pair<std::string, std::size_t>> used_;
    std::unordered_map<std::string, std::int32_t> used_index_;
    std::int32_t current_ = -1;
    std::unordered_map<std::string, std::int32_t> textures_;  // by resource name

    std::vector<std::uint32_t> corners_;
    std::vector<std::int32_t> corner_uvs_;
};

double ObjParser::Real(std::string_view token, const char* what) const {
    double value = 0.0;
    if (token.empty()) Fail(std::string(what) + " has too few numbers");
    if (!ParseReal(token, value)) {
        Fail(Quoted(token) + " in " + what + " is not a number");
    }
    return value;
}

void ObjParser::ReadVertex(Tokens& tokens) {
    if (mesh_.vertices.size() == kMaxElements) {
        Fail("more than " + std::to_string(kMaxElements) + " vertices");
    }
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k) {
        const double value = Real(tokens.Next(), "vertex");
        if (!(std::abs(value) <= std::numeric_limits<float>::max())) {
            Fail("vertex " + std::to_string(mesh_.vertices.size() + 1) + " is not finite");
        }
        p[k] = static_cast<float>(value);
    }
    mesh_.vertices.push_back(p);  // an optional w, or a vertex colour, is ignored
}

void ObjParser::ReadTextureCoordinate(Tokens& tokens) {
    if (uvs_.size() == kMaxElements) {
        Fail("more than " + std::to_string(kMaxElements) + " texture coordinates");
    }
    Eigen::Vector2f uv = Eigen::Vector2f::Zero();
    for (int k = 0; k < 2; ++k) {
        const std::string_view token = tokens.Next();
        if (token.empty() && k == 1) break;  // v defaults to 0
        const double value = Real(token, "texture coordinate");
        if (!(std::abs(value) <= std::numeric_limits<float>::max())) {
            Fail("texture coordinate " + std::to_string(uvs_.size() + 1) + " is not finite");
        }
        uv[k] = static_cast<float>(value);
    }
    uvs_.push_back(uv);
}

std::uint32_t ObjParser::Resolve(std::int64_t index, std::size_t count, Forward& forward) {
    const auto n = static_cast<std::int64_t>(count);  // count <= kMaxElements
    if (index > 0 && index <= n) return static_cast<std::uint32_t>(index - 1);
    if (index < 0 && index >= -n) return static_cast<std::uint32_t>(n + index);
    // A positive index may name a vertex the file defines further on: checked at the end.
    if (index > n && index <= static_cast<std::int64_t>(kMaxElements)) {
        if (index > forward.largest) {
            forward.largest = index;
            forward.line = line_;
        }
        return static_cast<std::uint32_t>(index - 1);
    }
    Fail(std::string(forward.what) + " index " + std::to_string(index) + " is out of range (" +
         std::to_string(count) + " defined so far)");
}

void ObjParser::CheckForward(const Forward& forward, std::size_t count) {
    if (forward.largest <= static_cast<std::int64_t>(count)) return;
    line_ = forward.line;
    Fail(std::string(forward.what) + " index " + std::to_string(forward.largest) +
         " is out of range (the file defines " + std::to_string(count) + ")");
}

void ObjParser::ReadFace(Tokens& tokens) {
    corners_.clear();
    corner_uvs_.clear();
    bool all_uvs = true;
    for (std::string_view token = tokens.Next(); !token.empty(); token = tokens.Next()) {
        const char* at = token.data();
        const char* end = at + token.size();
        std::int64_t v = 0, vt = 0, vn = 0;
        bool has_vt = false, ok = ParseIndex(at, end, v);
        if (ok && at != end && *at == '/') {
            ++at;
            if (at != end && *at == '/') {
                ++at;
                ok = ParseIndex(at, end, vn);  // v//vn: normals are not read
            } else {
                ok = ParseIndex(at, end, vt);
                has_vt = true;
                if (ok && at != end && *at == '/') {
                    ++at;
                    ok = ParseIndex(at, end, vn);
                }
            }
        }
        if (!ok || at != end) Fail("malformed face corner " + Quoted(token));
        corners_.push_back(Resolve(v, mesh_.vertices.size(), forward_vertex_));
        if (has_vt) {
            corner_uvs_.push_back(static_cast<std::int32_t>(Resolve(vt, uvs_.size(), forward_uv_)));
        } else {
            all_uvs = false;
        }
    }
    if (corners_.empty()) Fail("face without corners");
    // A polygon as a fan around its first corner; triangles with a repeated corner (no area, and
    // every face of one or two corners) are dropped.
    for (std::size_t k = 1; k + 1 < corners_.size(); ++k) {
        const std::array<std::uint32_t, 3> face = {corners_[0], corners_[k], corners_[k + 1]};
        if (face[0] == face[1] || face[1] == face[2] || face[0] == face[2]) continue;
        if (mesh_.faces.size() == kMaxElements) {
            Fail("more than " + std::to_string(kMaxElements) + " triangles");
        }
        mesh_.faces.push_back(face);
        face_material_.push_back(current_);
        if (all_uvs) {
            face_uvs_.push_back({corner_uvs_[0], corner_uvs_[k], corner_uvs_[k + 1]});
            any_uvs_ = true;
        } else {
            face_uvs_.push_back({-1, -1, -1});
        }
    }
}

void ObjParser::ReadLibraries(Tokens& tokens) {
    bool any = false;
    for (std::string_view token = tokens.Next(); !token.empty(); token = tokens.Next()) {
        any = true;
        std::string library = ResourceName(token);
        if (libraries_.insert(library).second) ReadLibrary(library);
    }
    if (!any) Fail("mtllib without a file name");
}

void ObjParser::ReadLibrary(const std::string& library) {
    std::vector<std::uint8_t> bytes;
    try {
        bytes = resources_(library);
    } catch (const Error& error) {
        Fail("cannot read mtllib " + Quoted(library) + ": " + error.what());
    }
    const std::string where = name_ + ": " + detail::Printable(library, kNameLimit) + ":";
    LineReader lines({reinterpret_cast<const char*>(bytes.data()), bytes.size()});
    auto fail = [&](const std::string& problem) { FailIn(where, lines.number(), problem); };
    Material* material = nullptr;
    std::string_view line;
    while (lines.Next(line)) {
        Tokens tokens(line);
        const std::string_view key = tokens.Next();
        if (key == "newmtl") {
            const std::string_view name = tokens.Rest();
            if (name.empty()) fail("newmtl without a name");
            const auto [entry, added] = material_index_.try_emplace(std::string(name), 0);
            entry->second = materials_.size();  // a later definition of a name replaces it
            material = &materials_.emplace_back();
        } else if (key == "Kd") {
            if (material == nullptr) continue;  // nothing to apply it to
            const std::string_view first = tokens.Next();
            if (first == "spectral" || first == "xyz") continue;  // not read: keeps the grey
            double rgb[3] = {0.0, 0.0, 0.0};
            for (int k = 0; k < 3; ++k) {
                const std::string_view token = k == 0 ? first : tokens.Next();
                if (token.empty() && k > 0) {  // "Kd r" is grey r
                    rgb[k] = rgb[0];
                    continue;
                }
                if (token.empty()) fail("Kd without a colour");
                if (!ParseReal(token, rgb[k]) || !std::isfinite(rgb[k])) {
                    fail(Quoted(token) + " in Kd is not a finite number");
                }
            }
            for (int k = 0; k < 3; ++k) {
                material->colour[k] =
                    static_cast<std::uint8_t>(std::lround(std::clamp(rgb[k], 0.0, 1.0) * 255.0));
            }
        } else if (key == "map_Kd") {
            if (material == nullptr) continue;
            // Options come first; the rest of the statement is the file name.
            std::string_view file;
            while (true) {
                Tokens before = tokens;
                const std::string_view token = tokens.Next();
                const auto option =
                    std::find_if(std::begin(kMapOptions), std::end(kMapOptions),
                                 [&](const MapOption& o) { return o.name == token; });
                if (option == std::end(kMapOptions)) {
                    file = before.Rest();
                    break;
                }
                // The values an option must take, then those of its optional ones that are
                // numbers (the file name follows).
                for (int k = 0; k < option->most; ++k) {
                    Tokens value = tokens;
                    double number = 0.0;
                    const std::string_view argument = value.Next();
                    if (k >= option->least && (argument.empty() || !ParseReal(argument, number))) {
                        break;
                    }
                    if (argument.empty()) {
                        fail("map_Kd option " + std::string(token) + " lacks its value");
                    }
                    tokens = value;
                }
            }
            if (file.empty()) fail("map_Kd without a file name");
            material->texture = ResourceName(file);
            material->library = library;
            material->line = lines.number();
        }
    }
}

void ObjParser::UseMaterial(std::string_view name) {
    if (name.empty()) Fail("usemtl without a name");
    const auto [entry, added] =
        used_index_.try_emplace(std::string(name), static_cast<std::int32_t>(used_.size()));
    if (added) used_.emplace_back(entry->first, line_);
    current_ = entry->second;
}

std::int32_t ObjParser::TextureOf(Material& material) {
    if (material.loaded != -2) return material.loaded;
    material.loaded = -1;
    if (material.texture.empty()) return -1;
    const auto cached = textures_.find(material.texture);
    if (cached != textures_.end()) return material.loaded = cached->second;
    const std::string where = name_ + ": " + detail::Printable(material.library, kNameLimit) + ":" +
                              std::to_string(material.line) + ": map_Kd " +
                              Quoted(material.texture);
    std::vector<std::uint8_t> bytes;
    try {
        bytes = resources_(material.texture);
    } catch (const Error& error) {
        throw FormatError(where + ": cannot read the texture: " + error.what());
    }
    mesh_.textures.push_back(detail::DecodeTexture(bytes, where));
    mesh_.textures.back().name = material.texture;
    material.loaded = static_cast<std::int32_t>(mesh_.textures.size() - 1);
    textures_.emplace(material.texture, material.loaded);
    return material.loaded;
}

void ObjParser::Finish() {
    const std::size_t faces = mesh_.faces.size();
    CheckForward(forward_vertex_, mesh_.vertices.size());
    CheckForward(forward_uv_, uvs_.size());
    if (faces == 0) throw InvalidInput(name_ + ": the mesh has no faces");
    // Each usemtl name, resolved to its material.
    std::vector<Material*> used(used_.size());
    for (std::size_t i = 0; i < used_.size(); ++i) {
        const auto found = material_index_.find(used_[i].first);
        if (found == material_index_.end()) {
            line_ = used_[i].second;
            Fail("usemtl " + Quoted(used_[i].first) + ": no mtllib defines that material");
        }
        used[i] = &materials_[found->second];
    }
    const bool coloured = std::any_of(face_material_.begin(), face_material_.end(),
                                      [](std::int32_t m) { return m >= 0; });
    if (!coloured) return;
    mesh_.face_colours.resize(faces, kDefaultGrey);
    std::vector<std::int32_t> texture(faces, -1);
    bool textured = false;
    for (std::size_t f = 0; f < faces; ++f) {
        if (face_material_[f] < 0) continue;
        Material& material = *used[static_cast<std::size_t>(face_material_[f])];
        mesh_.face_colours[f] = material.colour;
        // A texture is read only when a face with texture coordinates shows it.
        if (any_uvs_ && face_uvs_[f][0] >= 0 && !material.texture.empty()) {
            texture[f] = TextureOf(material);
            textured = true;
        }
    }
    if (!textured) return;
    mesh_.face_textures = std::move(texture);
    mesh_.face_uvs.resize(faces);
    for (std::size_t f = 0; f < faces; ++f) {
        auto& uv = mesh_.face_uvs[f];
        if (mesh_.face_textures[f] < 0) {
            uv.fill(Eigen::Vector2f::Zero());
            continue;
        }
        for (int k = 0; k < 3; ++k) uv[k] = uvs_[static_cast<std::size_t>(face_uvs_[f][k])];
    }
}

TriangleMesh ObjParser::Parse() {
    LineReader lines(text_);
    std::string_view line;
    while (lines.Next(line)) {
        line_ = lines.number();
        Tokens tokens(line);
        const std::string_view key = tokens.Next();
        if (key.empty()) continue;
        if (key == "v") {
            ReadVertex(tokens);
        } else if (key == "vt") {
            ReadTextureCoordinate(tokens);
        } else if (key == "f" || key == "fo") {
            ReadFace(tokens);
        } else if (key == "mtllib") {
            ReadLibraries(tokens);
        } else if (key == "usemtl") {
            UseMaterial(tokens.Rest());
        }
        // Everything else (vn, vp, o, g, s, l, p, curves, ...) is not needed.
    }
    Finish();
    return std::move(mesh_);
}

}  // namespace

TriangleMesh ParseObj(std::span<const std::uint8_t> bytes, const std::string& name,
                      const ResourceReader& resources) {
    return ObjParser(bytes, name, resources).Parse();
}

TriangleMesh LoadObj(const std::filesystem::path& path) {
    const auto bytes = detail::ReadFileBytes(path);
    const std::filesystem::path folder = path.parent_path();
    const ResourceReader from_folder = [&folder](const std::string& relative) {
        return detail::ReadFileBytes(folder / relative);
    };
    return ParseObj(bytes, path.string(), from_folder);
}

}  // namespace oe3d::io
