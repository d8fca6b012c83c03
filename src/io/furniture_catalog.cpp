#include "oe3d/io/furniture_catalog.h"

#include <zip.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <utility>

#include "file_bytes.h"
#include "oe3d/core/error.h"
#include "oe3d/core/text.h"
#include "oe3d/io/obj.h"

namespace oe3d::io {

namespace {

constexpr const char* kPropertiesEntry = "PluginFurnitureCatalog.properties";

// Appends code point `cp` as UTF-8.
void AppendUtf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
        out += static_cast<char>(cp);
    } else if (cp < 0x800) {
        out += static_cast<char>(0xC0 | (cp >> 6));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += static_cast<char>(0xE0 | (cp >> 12));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
        out += static_cast<char>(0xF0 | (cp >> 18));
        out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    }
}

bool IsValidUtf8(const std::vector<std::uint8_t>& bytes) {
    std::size_t i = 0;
    while (i < bytes.size()) {
        const std::uint8_t b = bytes[i];
        int follow = 0;
        std::uint32_t cp = 0;
        if (b < 0x80) {
            ++i;
            continue;
        } else if ((b & 0xE0) == 0xC0) {
            follow = 1;
            cp = b & 0x1Fu;
        } else if ((b & 0xF0) == 0xE0) {
            follow = 2;
            cp = b & 0x0Fu;
        } else if ((b & 0xF8) == 0xF0) {
            follow = 3;
            cp = b & 0x07u;
        } else {
            return false;
        }
        if (i + static_cast<std::size_t>(follow) >= bytes.size()) return false;
        for (int k = 1; k <= follow; ++k) {
            const std::uint8_t c = bytes[i + static_cast<std::size_t>(k)];
            if ((c & 0xC0) != 0x80) return false;
            cp = (cp << 6) | (c & 0x3Fu);
        }
        // Overlong forms, surrogates and code points past U+10FFFF are not UTF-8.
        static constexpr std::array<std::uint32_t, 4> kMin = {0, 0x80, 0x800, 0x10000};
        if (cp < kMin[static_cast<std::size_t>(follow)] || cp > 0x10FFFF ||
            (cp >= 0xD800 && cp <= 0xDFFF)) {
            return false;
        }
        i += static_cast<std::size_t>(follow) + 1;
    }
    return true;
}

bool IsPropertiesBlank(char c) { return c == ' ' || c == '\t' || c == '\f'; }

int HexValue(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

// Java's loadConvert: resolves the escapes of a key or a value. UTF-16 surrogate pairs written
// as two \u escapes become one code point; a lone surrogate becomes U+FFFD.
std::string Unescape(std::string_view text, const std::string& name, int line) {
    std::string out;
    out.reserve(text.size());
    std::uint32_t pending_high = 0;  // a high surrogate waiting for its low half
    auto flush_high = [&] {
        if (pending_high != 0) AppendUtf8(out, 0xFFFD);
        pending_high = 0;
    };
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c != '\\' || i + 1 >= text.size()) {
            flush_high();
            out += c;
            continue;
        }
        const char e = text[++i];
        if (e == 'u') {
            std::uint32_t unit = 0;
            for (int k = 0; k < 4; ++k) {
                const int h = i + 1 < text.size() ? HexValue(text[i + 1]) : -1;
                if (h < 0) {
                    throw FormatError(name + ":" + std::to_string(line) +
                                      ": malformed \\uxxxx escape");
                }
                unit = unit * 16 + static_cast<std::uint32_t>(h);
                ++i;
            }
            if (unit >= 0xD800 && unit <= 0xDBFF) {
                flush_high();
                pending_high = unit;
            } else if (unit >= 0xDC00 && unit <= 0xDFFF) {
                if (pending_high != 0) {
                    AppendUtf8(out, 0x10000 + ((pending_high - 0xD800) << 10) + (unit - 0xDC00));
                    pending_high = 0;
                } else {
                    AppendUtf8(out, 0xFFFD);
                }
            } else {
                flush_high();
                AppendUtf8(out, unit);
            }
            continue;
        }
        flush_high();
        switch (e) {
            case 't':
                out += '\t';
                break;
            case 'n':
                out += '\n';
                break;
            case 'r':
                out += '\r';
                break;
            case 'f':
                out += '\f';
                break;
            default:
                out += e;
                break;
        }
    }
    flush_high();
    return out;
}

// The number of backslashes that end `text`.
std::size_t TrailingBackslashes(std::string_view text) {
    std::size_t n = 0;
    while (n < text.size() && text[text.size() - 1 - n] == '\\') ++n;
    return n;
}

std::string LowerAscii(std::string text) {
    for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return text;
}

std::string StripSlash(std::string path) {
    while (!path.empty() && path.front() == '/') path.erase(path.begin());
    return path;
}

// The folder part of an entry name ("a/b/c.obj" -> "a/b"), "" at the root.
std::string EntryFolder(const std::string& entry) {
    const auto slash = entry.rfind('/');
    return slash == std::string::npos ? std::string() : entry.substr(0, slash);
}

// `relative` resolved against `folder` inside an archive: '\' read as '/', "." and ".."
// components applied; nullopt when ".." climbs above the archive's root.
std::optional<std::string> ResolveEntry(const std::string& folder, std::string relative) {
    std::replace(relative.begin(), relative.end(), '\\', '/');
    std::vector<std::string> parts;
    auto push = [&](std::string_view path) {
        std::size_t start = 0;
        while (start <= path.size()) {
            std::size_t end = path.find('/', start);
            if (end == std::string_view::npos) end = path.size();
            const std::string_view part = path.substr(start, end - start);
            if (part == "..") {
                if (parts.empty()) return false;
                parts.pop_back();
            } else if (!part.empty() && part != ".") {
                parts.emplace_back(part);
            }
            start = end + 1;
        }
        return true;
    };
    if (!push(folder) || !push(relative)) return std::nullopt;
    std::string joined;
    for (const auto& part : parts) {
        if (!joined.empty()) joined += '/';
        joined += part;
    }
    return joined;
}

double PositiveSize(const std::map<std::string, std::string>& props, const std::string& key,
                    const std::string& where) {
    const auto it = props.find(key);
    if (it == props.end()) throw FormatError(where + ": no " + key);
    const auto value = detail::ParseDouble(it->second);
    if (!value || !std::isfinite(*value) || *value <= 0.0) {
        throw FormatError(where + ": " + key + " " + Quoted(it->second) +
                          " is not a positive number");
    }
    return *value;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The archive.

struct FurnitureArchive::Zip {
    zip_t* handle = nullptr;
    ~Zip() {
        if (handle != nullptr) zip_discard(handle);
    }
};

FurnitureArchive::FurnitureArchive(const std::filesystem::path& path)
    : path_(path), zip_(std::make_unique<Zip>()) {
    std::error_code error;
    if (!std::filesystem::exists(path, error)) throw IoError(path.string() + ": no such file");
    if (std::filesystem::is_directory(path, error)) {
        throw IoError(path.string() + ": is a directory, not a .sh3f file");
    }
    int code = 0;
    zip_->handle = zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code);
    if (zip_->handle == nullptr) {
        zip_error_t zip_error;
        zip_error_init_with_code(&zip_error, code);
        const std::string reason = zip_error_strerror(&zip_error);
        zip_error_fini(&zip_error);
        if (code == ZIP_ER_OPEN || code == ZIP_ER_READ) {
            throw IoError(path.string() + ": cannot open: " + reason);
        }
        throw FormatError(path.string() + ": not a readable zip (.sh3f) file: " + reason);
    }
}

FurnitureArchive::~FurnitureArchive() = default;
FurnitureArchive::FurnitureArchive(FurnitureArchive&&) noexcept = default;
FurnitureArchive& FurnitureArchive::operator=(FurnitureArchive&&) noexcept = default;

std::vector<std::string> FurnitureArchive::Entries() const {
    std::vector<std::string> names;
    const zip_int64_t n = zip_get_num_entries(zip_->handle, 0);
    for (zip_int64_t i = 0; i < n; ++i) {
        const char* name = zip_get_name(zip_->handle, static_cast<zip_uint64_t>(i), 0);
        if (name != nullptr) names.emplace_back(name);
    }
    return names;
}

bool FurnitureArchive::Contains(const std::string& entry) const {
    return zip_name_locate(zip_->handle, StripSlash(entry).c_str(), 0) >= 0;
}

std::vector<std::uint8_t> FurnitureArchive::Read(const std::string& entry) const {
    const std::string name = StripSlash(entry);
    const std::string where = path_.string() + ": " + Quoted(name);
    const zip_int64_t index = zip_name_locate(zip_->handle, name.c_str(), 0);
    if (index < 0) throw FormatError(where + ": no such entry");
    zip_stat_t stat;
    zip_stat_init(&stat);
    if (zip_stat_index(zip_->handle, static_cast<zip_uint64_t>(index), 0, &stat) != 0 ||
        (stat.valid & ZIP_STAT_SIZE) == 0) {
        throw FormatError(where + ": cannot read the entry's size: " + zip_strerror(zip_->handle));
    }
    // Models and textures are a few MB; anything past 1 GiB is a lying header.
    if (stat.size > (1ull << 30)) throw FormatError(where + ": entry larger than 1 GiB");
    zip_file_t* file = zip_fopen_index(zip_->handle, static_cast<zip_uint64_t>(index), 0);
    if (file == nullptr) {
        throw FormatError(where + ": cannot open the entry: " + zip_strerror(zip_->handle));
    }
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(stat.size));
    zip_uint64_t done = 0;
    std::string failure;
    while (done < stat.size) {
        const zip_int64_t got = zip_fread(file, bytes.data() + done, stat.size - done);
        if (got < 0) {
            failure = zip_file_strerror(file);
            break;
        }
        if (got == 0) {
            failure = "entry shorter than its header says";
            break;
        }
        done += static_cast<zip_uint64_t>(got);
    }
    // A read to the end checks the CRC; one more byte must not come.
    if (failure.empty()) {
        std::uint8_t extra = 0;
        const zip_int64_t got = zip_fread(file, &extra, 1);
        if (got < 0) failure = zip_file_strerror(file);
        if (got > 0) failure = "entry longer than its header says";
    }
    zip_fclose(file);
    if (!failure.empty()) throw FormatError(where + ": corrupt entry: " + failure);
    return bytes;
}

// ---------------------------------------------------------------------------------------------
// Properties.

std::string PropertiesText(const std::vector<std::uint8_t>& bytes) {
    if (IsValidUtf8(bytes)) return std::string(bytes.begin(), bytes.end());
    std::string out;
    out.reserve(bytes.size() + bytes.size() / 8);
    for (const std::uint8_t b : bytes) AppendUtf8(out, b);
    return out;
}

std::map<std::string, std::string> ParseJavaProperties(std::string_view text,
                                                       const std::string& name) {
    std::map<std::string, std::string> props;
    std::size_t pos = 0;
    int line_number = 0;
    // The next natural line (without its terminator: \n, \r or \r\n), or false at the end.
    auto next_line = [&](std::string_view& line) {
        if (pos >= text.size()) return false;
        std::size_t end = pos;
        while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
        line = text.substr(pos, end - pos);
        pos = end;
        if (pos < text.size() && text[pos++] == '\r' && pos < text.size() && text[pos] == '\n') {
            ++pos;
        }
        ++line_number;
        return true;
    };
    std::string_view natural;
    while (next_line(natural)) {
        const int first_line = line_number;
        std::size_t start = 0;
        while (start < natural.size() && IsPropertiesBlank(natural[start])) ++start;
        if (start == natural.size()) continue;                         // blank line
        if (natural[start] == '#' || natural[start] == '!') continue;  // comment
        std::string logical(natural.substr(start));
        // Continuation: an odd number of trailing backslashes joins the next natural line.
        while (TrailingBackslashes(logical) % 2 == 1) {
            logical.pop_back();
            std::string_view more;
            if (!next_line(more)) break;
            std::size_t skip = 0;
            while (skip < more.size() && IsPropertiesBlank(more[skip])) ++skip;
            logical.append(more.substr(skip));
        }
        // The key ends at the first unescaped '=', ':' or blank.
        std::size_t key_end = 0;
        bool escaped = false;
        bool has_separator = false;
        for (; key_end < logical.size(); ++key_end) {
            const char c = logical[key_end];
            if (escaped) {
                escaped = false;
                continue;
            }
            if (c == '\\') {
                escaped = true;
            } else if (c == '=' || c == ':') {
                has_separator = true;
                break;
            } else if (IsPropertiesBlank(c)) {
                break;
            }
        }
        std::size_t value_start = key_end + (has_separator ? 1 : 0);
        while (value_start < logical.size()) {
            const char c = logical[value_start];
            if (!IsPropertiesBlank(c)) {
                if (!has_separator && (c == '=' || c == ':')) {
                    has_separator = true;
                } else {
                    break;
                }
            }
            ++value_start;
        }
        const std::string_view whole(logical);
        std::string key = Unescape(whole.substr(0, key_end), name, first_line);
        std::string value =
            Unescape(whole.substr(std::min(value_start, whole.size())), name, first_line);
        props[std::move(key)] = std::move(value);
    }
    return props;
}

// ---------------------------------------------------------------------------------------------
// Catalogues.

FurnitureCatalog ReadFurnitureCatalog(const std::filesystem::path& sh3f) {
    return ReadFurnitureCatalog(FurnitureArchive(sh3f));
}

FurnitureCatalog ReadFurnitureCatalog(const FurnitureArchive& archive) {
    const std::string file = archive.path().string();
    if (!archive.Contains(kPropertiesEntry)) {
        throw FormatError(file + ": no " + std::string(kPropertiesEntry) +
                          " (not a Sweet Home 3D furniture catalogue)");
    }
    const std::string properties_name = file + ":" + kPropertiesEntry;
    const auto props =
        ParseJavaProperties(PropertiesText(archive.Read(kPropertiesEntry)), properties_name);
    auto get = [&props](const std::string& key) {
        const auto it = props.find(key);
        return it == props.end() ? std::string() : it->second;
    };

    FurnitureCatalog catalogue;
    catalogue.path = archive.path();
    catalogue.name = get("name");
    catalogue.licence = get("license");
    const std::string stem = archive.path().stem().string();

    // Every entry by folder, for the per-model licence files.
    std::map<std::string, std::vector<std::string>> licence_files;
    for (const auto& entry : archive.Entries()) {
        const auto slash = entry.rfind('/');
        const std::string base = slash == std::string::npos ? entry : entry.substr(slash + 1);
        const std::string lower = LowerAscii(base);
        if (lower.find("licence") != std::string::npos ||
            lower.find("license") != std::string::npos) {
            licence_files[EntryFolder(entry)].push_back(entry);
        }
    }
    for (auto& [folder, files] : licence_files) std::sort(files.begin(), files.end());

    std::set<std::string> ids;
    for (int n = 1; props.count("name#" + std::to_string(n)) != 0; ++n) {
        const std::string suffix = "#" + std::to_string(n);
        FurnitureModel model;
        model.catalogue = stem;
        model.index = n;
        model.name = get("name" + suffix);
        const std::string where =
            properties_name + ": model " + std::to_string(n) + " (" + Quoted(model.name) + ")";
        model.model_path = StripSlash(get("model" + suffix));
        if (model.model_path.empty())
            throw FormatError(where + ": no model path (model" + suffix + ")");
        if (!archive.Contains(model.model_path)) {
            throw FormatError(where + ": the archive has no " + Quoted(model.model_path));
        }
        std::string id = get("id" + suffix);
        if (const auto hash = id.rfind('#'); hash != std::string::npos) id = id.substr(hash + 1);
        if (id.empty()) {
            id = std::filesystem::path(model.model_path).stem().string();
        }
        if (!ids.insert(id).second) throw FormatError(where + ": id " + Quoted(id) + " twice");
        model.id = id;
        model.category = get("category" + suffix);
        model.creator = get("creator" + suffix);
        model.licence = catalogue.licence;
        model.icon_path = StripSlash(get("icon" + suffix));
        model.size_cm = {PositiveSize(props, "width" + suffix, where),
                         PositiveSize(props, "depth" + suffix, where),
                         PositiveSize(props, "height" + suffix, where)};
        model.door_or_window = get("doorOrWindow" + suffix) == "true";
        if (const std::string rotation = get("modelRotation" + suffix); !rotation.empty()) {
            const auto tokens = detail::SplitBlanks(rotation);
            bool ok = tokens.size() == 9;
            for (std::size_t i = 0; ok && i < 9; ++i) {
                const auto value = detail::ParseDouble(tokens[i]);
                ok = value && std::isfinite(*value);
                if (ok)
                    model.rotation(static_cast<Eigen::Index>(i / 3),
                                   static_cast<Eigen::Index>(i % 3)) = *value;
            }
            if (!ok) {
                throw FormatError(where + ": modelRotation " + Quoted(rotation) +
                                  " is not 9 numbers");
            }
        }
        const std::string folder = EntryFolder(model.model_path);
        if (!folder.empty()) {
            if (const auto it = licence_files.find(folder); it != licence_files.end()) {
                model.licence_file = it->second.front();
            }
        }
        catalogue.models.push_back(std::move(model));
    }
    return catalogue;
}

TriangleMesh LoadFurnitureMesh(const FurnitureArchive& archive, const FurnitureModel& model) {
    const std::string folder = EntryFolder(model.model_path);
    const std::string name = archive.path().string() + ":" + model.model_path;
    const ResourceReader resources = [&archive, &folder](const std::string& relative) {
        auto entry = ResolveEntry(folder, relative);
        // An absolute path written by the modeller's machine: the file of that name beside
        // the OBJ, when there is one.
        const bool absolute =
            !relative.empty() && (relative.front() == '/' || relative.front() == '\\' ||
                                  (relative.size() > 1 && relative[1] == ':'));
        if (absolute) {
            std::string base = relative;
            std::replace(base.begin(), base.end(), '\\', '/');
            base = base.substr(base.rfind('/') + 1);
            entry = ResolveEntry(folder, base);
        }
        if (!entry || !archive.Contains(*entry)) {
            throw IoError("no such entry in the archive");
        }
        return archive.Read(*entry);
    };
    const auto bytes = archive.Read(model.model_path);
    return ParseObj(bytes, name, resources);
}

TriangleMesh PlaceFurniture(TriangleMesh mesh, const FurnitureModel& model) {
    if (mesh.vertices.empty()) return mesh;
    const Eigen::Matrix3f rotation = model.rotation.cast<float>();
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
    Eigen::Vector3f hi = -lo;
    for (auto& v : mesh.vertices) {
        v = rotation * v;
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
    }
    // Java3D axes: x = width, y = height, z = depth; sizes in centimetres.
    const Eigen::Vector3d target(model.size_cm.x(), model.size_cm.z(), model.size_cm.y());
    const Eigen::Vector3f extent = hi - lo;
    Eigen::Vector3f scale;
    for (int a = 0; a < 3; ++a) {
        scale[a] = extent[a] > 0.0f ? static_cast<float>(target[a] * 0.01 / extent[a]) : 0.0f;
    }
    const Eigen::Vector3f centre = 0.5f * (lo + hi);
    for (auto& v : mesh.vertices) {
        const Eigen::Vector3f s = (v - centre).cwiseProduct(scale);
        // y up -> z up, the front (+z in Java3D) toward -y: (x, y, z) -> (x, -z, y), the lowest
        // point on z = 0.
        v = Eigen::Vector3f(s.x(), -s.z(), (v.y() - lo.y()) * scale.y());
    }
    return mesh;
}

// ---------------------------------------------------------------------------------------------
// The catalogue table.

std::string SizeClassName(SizeClass size_class) {
    return size_class == SizeClass::kTableTop ? "table-top" : "furniture";
}

SizeClass ParseSizeClass(std::string_view text) {
    if (text == "table-top") return SizeClass::kTableTop;
    if (text == "furniture") return SizeClass::kFurniture;
    throw InvalidArgument("size class " + Quoted(text) + " is not table-top or furniture");
}

std::vector<CatalogueEntry> LoadCatalogueTable(const std::filesystem::path& path) {
    const auto bytes = detail::ReadFileBytes(path);
    const std::string text(bytes.begin(), bytes.end());
    std::vector<CatalogueEntry> entries;
    std::set<std::pair<std::string, std::string>> seen;
    std::map<std::string, SizeClass> category_class;
    bool header = false;
    std::size_t pos = 0;
    int line_number = 0;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string::npos) end = text.size();
        std::string line = text.substr(pos, end - pos);
        pos = end + 1;
        ++line_number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line.front() == '#') continue;
        const std::string where = path.string() + ":" + std::to_string(line_number);
        std::vector<std::string> fields;
        for (std::size_t start = 0;;) {
            const std::size_t tab = line.find('\t', start);
            fields.push_back(line.substr(start, tab == std::string::npos ? tab : tab - start));
            if (tab == std::string::npos) break;
            start = tab + 1;
        }
        if (!header) {
            const std::vector<std::string> expected = {"catalogue",  "model",   "category",
                                                       "size_class", "licence", "creator"};
            if (fields != expected) {
                throw FormatError(where + ": expected the header " +
                                  "catalogue<TAB>model<TAB>category<TAB>size_class<TAB>licence" +
                                  "<TAB>creator");
            }
            header = true;
            continue;
        }
        if (fields.size() != 6) {
            throw FormatError(where + ": " + std::to_string(fields.size()) +
                              " fields, expected 6 (tab-separated)");
        }
        CatalogueEntry entry;
        entry.catalogue = fields[0];
        entry.model = fields[1];
        entry.category = fields[2];
        try {
            entry.size_class = ParseSizeClass(fields[3]);
        } catch (const InvalidArgument& error) {
            throw FormatError(where + ": " + error.what());
        }
        entry.licence = fields[4];
        entry.creator = fields[5];
        if (entry.catalogue.empty() || entry.model.empty()) {
            throw FormatError(where + ": empty catalogue or model");
        }
        const bool folder_name =
            !entry.category.empty() &&
            std::all_of(entry.category.begin(), entry.category.end(), [](char c) {
                return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
            });
        if (!folder_name) {
            throw FormatError(where + ": category " + Quoted(entry.category) +
                              " is not a folder name ([a-z0-9_-]+)");
        }
        if (!seen.emplace(entry.catalogue, entry.model).second) {
            throw FormatError(where + ": " + entry.catalogue + " " + Quoted(entry.model) +
                              " listed twice");
        }
        const auto [it, inserted] = category_class.emplace(entry.category, entry.size_class);
        if (!inserted && it->second != entry.size_class) {
            throw FormatError(where + ": category " + Quoted(entry.category) +
                              " is both table-top and furniture");
        }
        entries.push_back(std::move(entry));
    }
    if (!header) throw FormatError(path.string() + ": no header line (an empty table)");
    return entries;
}

std::vector<FurnitureModel> ResolveCatalogueEntries(const std::vector<CatalogueEntry>& entries,
                                                    const std::filesystem::path& furniture_dir) {
    std::map<std::string, FurnitureCatalog> catalogues;
    std::vector<FurnitureModel> models;
    models.reserve(entries.size());
    for (const auto& entry : entries) {
        auto it = catalogues.find(entry.catalogue);
        if (it == catalogues.end()) {
            it = catalogues
                     .emplace(entry.catalogue,
                              ReadFurnitureCatalog(furniture_dir / (entry.catalogue + ".sh3f")))
                     .first;
        }
        const auto& list = it->second.models;
        const auto found = std::find_if(list.begin(), list.end(),
                                        [&](const auto& m) { return m.id == entry.model; });
        if (found == list.end()) {
            throw FormatError(it->second.path.string() + ": no model " + Quoted(entry.model) +
                              " (category " + entry.category + " of the catalogue table)");
        }
        models.push_back(*found);
    }
    return models;
}

}  // namespace oe3d::io
