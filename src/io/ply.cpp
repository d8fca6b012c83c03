#include "oe3d/io/ply.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string_view>

#include "file_bytes.h"
#include "oe3d/core/error.h"

namespace oe3d::io {
namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 20;
constexpr std::uint64_t kMaxMeshElements = std::uint64_t{1} << 26;  // vertices, triangles

enum class Format { kAscii, kLittleEndian, kBigEndian };

struct Type {
    char kind = 'F';  // 'F' float, 'I' signed, 'U' unsigned
    int size = 4;
};

std::optional<Type> ParseType(std::string_view name) {
    if (name == "char" || name == "int8") return Type{'I', 1};
    if (name == "uchar" || name == "uint8") return Type{'U', 1};
    if (name == "short" || name == "int16") return Type{'I', 2};
    if (name == "ushort" || name == "uint16") return Type{'U', 2};
    if (name == "int" || name == "int32") return Type{'I', 4};
    if (name == "uint" || name == "uint32") return Type{'U', 4};
    if (name == "float" || name == "float32") return Type{'F', 4};
    if (name == "double" || name == "float64") return Type{'F', 8};
    return std::nullopt;
}

struct Property {
    std::string name;
    Type type;
    bool list = false;
    Type count_type;  // of a list property
};

struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::vector<Property> properties;
};

// What a vertex property becomes.
enum class Role { kSkip, kX, kY, kZ, kNx, kNy, kNz, kRed, kGreen, kBlue };

Role RoleOf(const std::string& name) {
    if (name == "x") return Role::kX;
    if (name == "y") return Role::kY;
    if (name == "z") return Role::kZ;
    if (name == "nx") return Role::kNx;
    if (name == "ny") return Role::kNy;
    if (name == "nz") return Role::kNz;
    if (name == "red" || name == "diffuse_red") return Role::kRed;
    if (name == "green" || name == "diffuse_green") return Role::kGreen;
    if (name == "blue" || name == "diffuse_blue") return Role::kBlue;
    return Role::kSkip;
}

std::uint8_t ColourByte(double value, Type type) {
    if (!std::isfinite(value)) return 0;
    if (type.kind == 'F') value *= 255.0;
    return static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0, 255.0)));
}

class Reader {
  public:
    Reader(std::span<const std::uint8_t> bytes, const std::string& name)
        : bytes_(bytes), name_(name) {}

    PointCloud Read();
    TriangleMesh ReadMesh();

  private:
    [[noreturn]] void Fail(const std::string& problem) const {
        throw FormatError(name_ + ": " + problem);
    }
    void ParseHeader();
    // Binary: the next value of `type` (advancing), or Fail at the end of the data.
    double NextBinary(Type type);
    void SkipBinary(std::uint64_t bytes);
    // Ascii: the next token as a number (advancing), or Fail.
    std::string_view NextToken();
    double NextAscii(Type type);
    double Next(Type type) {
        return format_ == Format::kAscii ? NextAscii(type) : NextBinary(type);
    }
    std::uint64_t NextListCount(Type type);
    void SkipElement(const Element& element);
    // The vertices into `cloud`: one dropped for a non-finite coordinate, or, for a mesh
    // (`mesh`), a FormatError.
    void ReadVertices(const Element& element, PointCloud& cloud, bool mesh);
    // The faces, fan-triangulated, into `mesh` (indices unchecked), with their own colours into
    // mesh.face_colours when the element has red, green and blue.
    void ReadFaces(const Element& element, TriangleMesh& mesh);

    std::span<const std::uint8_t> bytes_;
    const std::string& name_;
    Format format_ = Format::kAscii;
    std::vector<Element> elements_;
    std::size_t position_ = 0;  // in bytes_
    std::string_view context_;  // element being read, for messages
};

void Reader::ParseHeader() {
    const std::string_view text(reinterpret_cast<const char*>(bytes_.data()), bytes_.size());
    bool first = true, has_format = false;
    while (true) {
        if (position_ >= text.size()) {
            Fail(first ? "not a PLY file (no 'ply' line)" : "header has no end_header line");
        }
        if (position_ > kMaxHeaderBytes) Fail("no end_header in the first megabyte");
        std::size_t end = text.find('\n', position_);
        const bool last = end == std::string_view::npos;
        if (last) end = text.size();
        const std::string_view line = text.substr(position_, end - position_);
        position_ = last ? text.size() : end + 1;
        const auto tokens = detail::SplitBlanks(line);
        if (first) {
            if (tokens.size() != 1 || tokens[0] != "ply") Fail("not a PLY file (no 'ply' line)");
            first = false;
            continue;
        }
        if (tokens.empty()) continue;
        const std::string_view key = tokens[0];
        if (key == "comment" || key == "obj_info") continue;
        if (key == "end_header") break;
        if (key == "format") {
            if (tokens.size() != 3) Fail("header format line needs a kind and a version");
            if (tokens[1] == "ascii") {
                format_ = Format::kAscii;
            } else if (tokens[1] == "binary_little_endian") {
                format_ = Format::kLittleEndian;
            } else if (tokens[1] == "binary_big_endian") {
                format_ = Format::kBigEndian;
            } else {
                Fail("unknown format '" + detail::Printable(tokens[1]) + "'");
            }
            if (tokens[2] != "1.0")
                Fail("unsupported version '" + detail::Printable(tokens[2]) + "'");
            has_format = true;
        } else if (key == "element") {
            if (tokens.size() != 3) Fail("header element line needs a name and a count");
            const auto count = detail::ParseUnsigned(tokens[2]);
            if (!count)
                Fail("element count '" + detail::Printable(tokens[2]) + "' is not a number");
            elements_.push_back(Element{std::string(tokens[1]), *count, {}});
        } else if (key == "property") {
            if (elements_.empty()) Fail("property before any element");
            Property property;
            if (tokens.size() == 5 && tokens[1] == "list") {
                const auto count_type = ParseType(tokens[2]);
                const auto item_type = ParseType(tokens[3]);
                if (!count_type || !item_type || count_type->kind == 'F') {
                    Fail("bad list property types '" + detail::Printable(tokens[2]) + " " +
                         detail::Printable(tokens[3]) + "'");
                }
                property = {std::string(tokens[4]), *item_type, true, *count_type};
            } else if (tokens.size() == 3) {
                const auto type = ParseType(tokens[1]);
                if (!type) Fail("unknown property type '" + detail::Printable(tokens[1]) + "'");
                property = {std::string(tokens[2]), *type, false, {}};
            } else {
                Fail("malformed property line '" + detail::Printable(line) + "'");
            }
            elements_.back().properties.push_back(std::move(property));
        } else {
            Fail("unknown header line '" + detail::Printable(key) + "'");
        }
    }
    if (!has_format) Fail("header has no format line");
}

double Reader::NextBinary(Type type) {
    const auto size = static_cast<std::size_t>(type.size);
    if (bytes_.size() - position_ < size) {
        Fail("data ends inside element '" + detail::Printable(context_) + "'");
    }
    std::uint8_t raw[8];
    std::memcpy(raw, bytes_.data() + position_, size);
    position_ += size;
    if ((format_ == Format::kBigEndian) != (std::endian::native == std::endian::big)) {
        for (std::size_t i = 0; i < size / 2; ++i) {
            const std::uint8_t swapped = raw[i];
            raw[i] = raw[size - 1 - i];
            raw[size - 1 - i] = swapped;
        }
    }
    auto load = [&]<typename T>(T value) {
        std::memcpy(&value, raw, sizeof(T));
        return static_cast<double>(value);
    };
    switch (type.kind) {
        case 'F':
            return size == 4 ? load(float{}) : load(double{});
        case 'U':
            return size == 1   ? load(std::uint8_t{})
                   : size == 2 ? load(std::uint16_t{})
                               : load(std::uint32_t{});
        default:
            return size == 1   ? load(std::int8_t{})
                   : size == 2 ? load(std::int16_t{})
                               : load(std::int32_t{});
    }
}

void Reader::SkipBinary(std::uint64_t bytes) {
    if (bytes_.size() - position_ < bytes) {
        Fail("data ends inside element '" + detail::Printable(context_) + "'");
    }
    position_ += static_cast<std::size_t>(bytes);
}

std::string_view Reader::NextToken() {
    const auto* text = reinterpret_cast<const char*>(bytes_.data());
    auto blank = [](char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
    };
    while (position_ < bytes_.size() && blank(text[position_])) ++position_;
    if (position_ == bytes_.size()) {
        Fail("data ends inside element '" + detail::Printable(context_) + "'");
    }
    const std::size_t start = position_;
    while (position_ < bytes_.size() && !blank(text[position_])) ++position_;
    return {text + start, position_ - start};
}

double Reader::NextAscii(Type type) {
    const std::string_view token = NextToken();
    const auto value = detail::ParseDouble(token);
    if (!value) {
        Fail("'" + detail::Printable(token) + "' in element '" + detail::Printable(context_) +
             "' is not a number");
    }
    if (type.kind != 'F' && std::isfinite(*value)) return std::trunc(*value);
    return *value;
}

std::uint64_t Reader::NextListCount(Type type) {
    const double count = Next(type);
    if (!(count >= 0.0) || count > 1e15) {
        Fail("negative or absurd list length in element '" + detail::Printable(context_) + "'");
    }
    return static_cast<std::uint64_t>(count);
}

void Reader::SkipElement(const Element& element) {
    context_ = element.name;
    if (element.properties.empty()) return;  // an element without properties has no data
    const bool fixed = std::none_of(element.properties.begin(), element.properties.end(),
                                    [](const Property& p) { return p.list; });
    if (format_ != Format::kAscii && fixed) {
        std::uint64_t record = 0;
        for (const Property& p : element.properties)
            record += static_cast<std::uint64_t>(p.type.size);
        if (element.count > (bytes_.size() - position_) / record) {
            Fail("data ends inside element '" + detail::Printable(element.name) + "'");
        }
        SkipBinary(element.count * record);
        return;
    }
    // Every item consumes at least one byte or token, so this loop ends at the data's end.
    for (std::uint64_t i = 0; i < element.count; ++i) {
        for (const Property& p : element.properties) {
            if (!p.list) {
                if (format_ == Format::kAscii) {
                    NextToken();
                } else {
                    SkipBinary(static_cast<std::uint64_t>(p.type.size));
                }
                continue;
            }
            const std::uint64_t n = NextListCount(p.count_type);
            if (format_ == Format::kAscii) {
                for (std::uint64_t k = 0; k < n; ++k) NextToken();
            } else {
                if (n > (bytes_.size() - position_) / static_cast<std::uint64_t>(p.type.size)) {
                    Fail("data ends inside element '" + detail::Printable(element.name) + "'");
                }
                SkipBinary(n * static_cast<std::uint64_t>(p.type.size));
            }
        }
    }
}

void Reader::ReadVertices(const Element& element, PointCloud& cloud, bool mesh) {
    context_ = element.name;
    std::vector<Role> roles;
    bool seen[10] = {};
    for (const Property& p : element.properties) {
        Role role = p.list ? Role::kSkip : RoleOf(p.name);
        if (seen[static_cast<int>(role)] && role != Role::kSkip) role = Role::kSkip;
        seen[static_cast<int>(role)] = true;
        roles.push_back(role);
    }
    auto has = [&](Role r) { return seen[static_cast<int>(r)]; };
    if (!has(Role::kX) || !has(Role::kY) || !has(Role::kZ)) {
        Fail("element vertex lacks x, y or z");
    }
    const bool normals = has(Role::kNx) && has(Role::kNy) && has(Role::kNz);
    const bool colours = has(Role::kRed) && has(Role::kGreen) && has(Role::kBlue);
    // Each vertex takes at least one byte: never reserve more than the data could hold.
    if (element.count > bytes_.size() - position_) {
        Fail("element vertex count " + std::to_string(element.count) +
             " is more than the data could hold");
    }
    cloud.points.reserve(static_cast<std::size_t>(element.count));
    cloud.width =
        static_cast<int>(std::min<std::uint64_t>(element.count, std::numeric_limits<int>::max()));
    cloud.height = 1;
    for (std::uint64_t i = 0; i < element.count; ++i) {
        Eigen::Vector3f p = Eigen::Vector3f::Zero(), n = Eigen::Vector3f::Zero();
        std::array<std::uint8_t, 3> rgb{};
        for (std::size_t k = 0; k < element.properties.size(); ++k) {
            const Property& property = element.properties[k];
            if (property.list) {
                const std::uint64_t count = NextListCount(property.count_type);
                for (std::uint64_t j = 0; j < count; ++j) Next(property.type);
                continue;
            }
            const double v = Next(property.type);
            switch (roles[k]) {
                case Role::kX:
                    p.x() = static_cast<float>(v);
                    break;
                case Role::kY:
                    p.y() = static_cast<float>(v);
                    break;
                case Role::kZ:
                    p.z() = static_cast<float>(v);
                    break;
                case Role::kNx:
                    n.x() = static_cast<float>(v);
                    break;
                case Role::kNy:
                    n.y() = static_cast<float>(v);
                    break;
                case Role::kNz:
                    n.z() = static_cast<float>(v);
                    break;
                case Role::kRed:
                    rgb[0] = ColourByte(v, property.type);
                    break;
                case Role::kGreen:
                    rgb[1] = ColourByte(v, property.type);
                    break;
                case Role::kBlue:
                    rgb[2] = ColourByte(v, property.type);
                    break;
                case Role::kSkip:
                    break;
            }
        }
        if (!p.allFinite()) {
            if (mesh) Fail("vertex " + std::to_string(i) + " is not finite");
            continue;
        }
        cloud.points.push_back(p);
        if (normals) cloud.normals.push_back(n);
        if (colours) cloud.colours.push_back(rgb);
    }
}

PointCloud Reader::Read() {
    ParseHeader();
    const auto vertex = std::find_if(elements_.begin(), elements_.end(),
                                     [](const Element& e) { return e.name == "vertex"; });
    if (vertex == elements_.end()) Fail("no vertex element");
    PointCloud cloud;
    for (auto element = elements_.begin(); element != vertex; ++element) SkipElement(*element);
    // Elements after the vertices are not needed and not checked.
    ReadVertices(*vertex, cloud, false);
    return cloud;
}

void Reader::ReadFaces(const Element& element, TriangleMesh& mesh) {
    context_ = element.name;
    // The corner list, and the face's own colour when it has one.
    std::ptrdiff_t corners = -1;
    std::ptrdiff_t colour[3] = {-1, -1, -1};
    for (std::size_t k = 0; k < element.properties.size(); ++k) {
        const Property& p = element.properties[k];
        const auto at = static_cast<std::ptrdiff_t>(k);
        if (p.list && corners < 0 && (p.name == "vertex_indices" || p.name == "vertex_index")) {
            if (p.type.kind == 'F') Fail("face property " + p.name + " holds non-integers");
            corners = at;
        } else if (!p.list) {
            const Role role = RoleOf(p.name);
            if (role == Role::kRed && colour[0] < 0) colour[0] = at;
            if (role == Role::kGreen && colour[1] < 0) colour[1] = at;
            if (role == Role::kBlue && colour[2] < 0) colour[2] = at;
        }
    }
    if (corners < 0) Fail("element face has no vertex_indices list");
    const bool coloured = colour[0] >= 0 && colour[1] >= 0 && colour[2] >= 0;
    // Each face takes at least one byte: never reserve more than the data could hold.
    if (element.count > bytes_.size() - position_) {
        Fail("element face count " + std::to_string(element.count) +
             " is more than the data could hold");
    }
    mesh.faces.reserve(static_cast<std::size_t>(element.count));
    if (coloured) mesh.face_colours.reserve(static_cast<std::size_t>(element.count));
    std::vector<std::uint32_t> polygon;
    for (std::uint64_t i = 0; i < element.count; ++i) {
        std::array<std::uint8_t, 3> rgb = {128, 128, 128};
        polygon.clear();
        for (std::size_t k = 0; k < element.properties.size(); ++k) {
            const Property& property = element.properties[k];
            const auto at = static_cast<std::ptrdiff_t>(k);
            if (property.list) {
                const std::uint64_t count = NextListCount(property.count_type);
                for (std::uint64_t j = 0; j < count; ++j) {
                    const double index = Next(property.type);
                    if (at != corners) continue;
                    if (!(index >= 0.0 && index < 4294967296.0)) {
                        Fail("face " + std::to_string(i) +
                             " has a negative or too large vertex index");
                    }
                    polygon.push_back(static_cast<std::uint32_t>(index));
                }
                continue;
            }
            const double v = Next(property.type);
            for (int c = 0; c < 3; ++c) {
                if (at == colour[c]) rgb[c] = ColourByte(v, property.type);
            }
        }
        // A polygon as a fan around its first corner; triangles with a repeated corner (no
        // area, and every face of fewer than three corners) are dropped.
        for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
            const std::array<std::uint32_t, 3> face = {polygon[0], polygon[k], polygon[k + 1]};
            if (face[0] == face[1] || face[1] == face[2] || face[0] == face[2]) continue;
            if (mesh.faces.size() == kMaxMeshElements) {
                Fail("more than " + std::to_string(kMaxMeshElements) + " triangles");
            }
            mesh.faces.push_back(face);
            if (coloured) mesh.face_colours.push_back(rgb);
        }
    }
}

TriangleMesh Reader::ReadMesh() {
    ParseHeader();
    auto named = [&](const char* name) {
        return std::find_if(elements_.begin(), elements_.end(),
                            [&](const Element& e) { return e.name == name; });
    };
    const auto vertex = named("vertex");
    const auto face = named("face");
    if (vertex == elements_.end()) Fail("no vertex element");
    if (face == elements_.end() || face->count == 0) {
        throw InvalidInput(name_ + ": the mesh has no faces (a point cloud: LoadPly reads it)");
    }
    if (vertex->count > kMaxMeshElements) {
        Fail("more than " + std::to_string(kMaxMeshElements) + " vertices");
    }
    if (face->count > kMaxMeshElements) {
        Fail("more than " + std::to_string(kMaxMeshElements) + " faces");
    }
    PointCloud cloud;
    TriangleMesh mesh;
    const auto last = std::max(vertex, face);
    for (auto element = elements_.begin(); element != last + 1; ++element) {
        if (element == vertex) {
            ReadVertices(*element, cloud, true);
        } else if (element == face) {
            ReadFaces(*element, mesh);
        } else {
            SkipElement(*element);
        }
    }
    // Elements after the vertices and faces are not needed and not checked.
    const std::size_t n = cloud.points.size();
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
        for (const std::uint32_t index : mesh.faces[f]) {
            if (index >= n) {
                Fail("face vertex index " + std::to_string(index) + " is out of range (" +
                     std::to_string(n) + " vertices)");
            }
        }
    }
    if (mesh.faces.empty()) {
        throw InvalidInput(name_ + ": the mesh has no faces (every face has a repeated corner)");
    }
    // Without colours of their own, faces take the mean of their corners' colours.
    if (mesh.face_colours.empty() && !cloud.colours.empty()) {
        mesh.face_colours.resize(mesh.faces.size());
        for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
            for (int c = 0; c < 3; ++c) {
                int sum = 0;
                for (const std::uint32_t index : mesh.faces[f]) sum += cloud.colours[index][c];
                mesh.face_colours[f][c] = static_cast<std::uint8_t>((sum + 1) / 3);
            }
        }
    }
    mesh.vertices = std::move(cloud.points);
    return mesh;
}

}  // namespace

PointCloud ParsePly(std::span<const std::uint8_t> bytes, const std::string& name) {
    return Reader(bytes, name).Read();
}

PointCloud LoadPly(const std::filesystem::path& path) {
    const auto bytes = detail::ReadFileBytes(path);
    return ParsePly(bytes, path.string());
}

TriangleMesh ParsePlyMesh(std::span<const std::uint8_t> bytes, const std::string& name) {
    return Reader(bytes, name).ReadMesh();
}

TriangleMesh LoadPlyMesh(const std::filesystem::path& path) {
    const auto bytes = detail::ReadFileBytes(path);
    return ParsePlyMesh(bytes, path.string());
}

}  // namespace oe3d::io
