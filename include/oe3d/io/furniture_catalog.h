// Sweet Home 3D furniture catalogues (.sh3f files, as Debian's sweethome3d-furniture installs
// them in /usr/share/sweethome3d/furniture) and the table that sorts their models into object
// categories (catalogue/sweethome3d-furniture.tsv, docs/catalogue.md).
//
// A .sh3f file is a zip archive holding PluginFurnitureCatalog.properties (Java properties:
// `key#N=value` for model N = 1, 2, ... until the first N without a name, as Sweet Home 3D
// reads them) and, per model, an OBJ with its MTL and textures. Models are read from inside the
// archive, never extracted to disk. The properties file is decoded as UTF-8 when it is valid
// UTF-8, else as ISO-8859-1 (what Java's PropertyResourceBundle does); strings are kept in UTF-8.
//
// Frames: a Sweet Home 3D model is y-up (Java3D), its front toward +z. Placed in a plan it is
// rotated by its modelRotation, then stretched so that its bounding box is width x height x
// depth (x, y, z). PlaceFurniture reproduces that and turns the result into oe3d's world
// (z up, front toward -y, metres), resting on z = 0 and centred on the z axis.
//
// Errors (one line naming the file): a missing .sh3f is IoError; a file that is not a zip, a
// corrupt entry (bad CRC, truncated), a missing properties file, a model without a `model`
// path, a size that is not a positive number or a modelRotation that is not 9 numbers is a
// FormatError; a model entry the archive does not hold is a FormatError naming both.
//
// Threading: free functions without shared state; a FurnitureArchive is one open zip file and
// must not be used by two threads at once (open one per thread).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "oe3d/io/mesh.h"

namespace oe3d::io {

// One model of a catalogue.
struct FurnitureModel {
    std::string catalogue;  // the .sh3f file's stem, e.g. "BlendSwap-CC-BY"
    int index = 0;          // N of the properties' key#N
    std::string id;         // the part of id#N after its last '#', e.g. "coffee_cup"
    std::string name;       // e.g. "Coffee cup"
    std::string category;   // the catalogue's own category, e.g. "Kitchen"
    std::string creator;
    std::string licence;       // the catalogue's license line
    std::string licence_file;  // an entry named *licen[cs]e* in the model's folder, or empty
    std::string model_path;    // the OBJ's entry in the archive, without a leading '/'
    std::string icon_path;     // the icon's entry, without a leading '/', or empty
    Eigen::Vector3d size_cm = Eigen::Vector3d::Zero();       // width, depth, height
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // modelRotation (row-major)
    bool door_or_window = false;
};

struct FurnitureCatalog {
    std::filesystem::path path;
    std::string name;                    // the catalogue's `name`
    std::string licence;                 // the catalogue's `license`, empty when it has none
    std::vector<FurnitureModel> models;  // in the order of N
};

// An open .sh3f (zip) file. Reading an entry checks its CRC.
class FurnitureArchive {
  public:
    explicit FurnitureArchive(const std::filesystem::path& path);
    ~FurnitureArchive();
    FurnitureArchive(FurnitureArchive&&) noexcept;
    FurnitureArchive& operator=(FurnitureArchive&&) noexcept;

    const std::filesystem::path& path() const { return path_; }
    // Every entry name, in the archive's order.
    std::vector<std::string> Entries() const;
    bool Contains(const std::string& entry) const;
    // The bytes of an entry (a leading '/' is ignored); FormatError naming the archive and the
    // entry when there is none or it cannot be read whole.
    std::vector<std::uint8_t> Read(const std::string& entry) const;

  private:
    struct Zip;
    std::filesystem::path path_;
    std::unique_ptr<Zip> zip_;
};

// Java properties (java.util.Properties.load): '#' and '!' comment lines, key and value split
// at the first unescaped '=', ':' or blank, a line ending in an odd number of backslashes
// continued on the next (its leading blanks skipped), escapes \t \n \r \f \uXXXX and \<c> = c.
// `text` is UTF-8; `name` names it in errors (a malformed \uXXXX is a FormatError with the line).
// A key given twice keeps its last value, as Java does.
std::map<std::string, std::string> ParseJavaProperties(std::string_view text,
                                                       const std::string& name);

// The bytes of a properties file as UTF-8 (UTF-8 kept, anything else read as ISO-8859-1).
std::string PropertiesText(const std::vector<std::uint8_t>& bytes);

// Lists a catalogue's models (reads only its properties file).
FurnitureCatalog ReadFurnitureCatalog(const std::filesystem::path& sh3f);
FurnitureCatalog ReadFurnitureCatalog(const FurnitureArchive& archive);

// A model's mesh as its OBJ says (its units, its axes), with MTL and textures from the archive.
TriangleMesh LoadFurnitureMesh(const FurnitureArchive& archive, const FurnitureModel& model);

// The mesh as Sweet Home 3D places it (see Frames above): rotated, stretched to the model's
// size, z up, in metres, resting on z = 0 and centred on the z axis. An axis along which the
// mesh is flat keeps zero extent.
TriangleMesh PlaceFurniture(TriangleMesh mesh, const FurnitureModel& model);

// The catalogue table: the models sorted into object categories.
//
// File format (TSV, UTF-8): '#' comment lines and blank lines ignored; one header line
// `catalogue<TAB>model<TAB>category<TAB>size_class<TAB>licence<TAB>creator`, then one row per
// model: the .sh3f stem, the model's id, its object category (a folder name: [a-z0-9_-]+),
// `table-top` or `furniture`, and the catalogue's licence and the creator as the catalogue
// says them (for attribution; the catalogue's own values are what a render writes).
enum class SizeClass { kTableTop, kFurniture };

std::string SizeClassName(SizeClass size_class);  // "table-top", "furniture"
SizeClass ParseSizeClass(std::string_view text);  // InvalidArgument for anything else

struct CatalogueEntry {
    std::string catalogue;
    std::string model;
    std::string category;
    SizeClass size_class = SizeClass::kTableTop;
    std::string licence;
    std::string creator;
};

// Reads the table. Errors (FormatError naming the file and line): a wrong header, a row
// without six fields, an unknown size class, a category that is not a folder name, a model
// listed twice, a category whose rows disagree on the size class. A missing file is IoError.
std::vector<CatalogueEntry> LoadCatalogueTable(const std::filesystem::path& path);

// The models the entries name, from the catalogues in `furniture_dir` (<dir>/<catalogue>.sh3f),
// in the entries' order. FormatError naming the table row's model and catalogue when a
// catalogue lacks it; IoError when a catalogue file is missing.
std::vector<FurnitureModel> ResolveCatalogueEntries(const std::vector<CatalogueEntry>& entries,
                                                    const std::filesystem::path& furniture_dir);

// Where Debian installs the catalogues.
inline constexpr const char* kDefaultFurnitureDir = "/usr/share/sweethome3d/furniture";

}  // namespace oe3d::io
