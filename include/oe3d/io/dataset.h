// Labelled collections of object views on disk, the input of cross-validation and of the
// simulated-teacher protocol.
//
// Layout: <root>/<category>/**/<view>.pcd|.ply|_depthcrop.png (any file io::IsCloudFile
// accepts; a Washington RGB-D crop view is listed once, by its _depthcrop.png). The category of a
// view is its first-level folder. Its instance (the physical object it shows) comes from
// <root>/instances.tsv when that file exists (lines `view<TAB>instance`, view path relative to
// root, '#' comments and blank lines ignored); otherwise from the second-level folder when the view
// lies in one (Washington RGB-D layout <category>/<instance>/<view>, e.g.
// ball/ball_1/ball_1_1_2_depthcrop.png, so that holding out instances holds out whole objects);
// otherwise it is empty (no instances). Files directly in <root> are ignored. Categories and views
// are sorted in natural order
// ("bowl_2" before "bowl_10"), so a dataset loads identically on every machine.
//
// Errors: a missing root is IoError; an empty dataset, an instances.tsv with a malformed
// line, a duplicate entry, a view that does not exist, or a view it does not list is
// InvalidInput. Messages are one line naming the file.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace oe3d::io {

struct DatasetView {
    std::filesystem::path path;  // absolute (root / relative)
    std::string relative;        // relative to the root, '/'-separated, e.g. "cup/cup_12.pcd"
    int category = -1;           // index into Dataset::categories
    std::string instance;        // physical object; empty when the dataset has no instances
};

struct Dataset {
    std::filesystem::path root;
    std::vector<std::string> categories;  // natural order
    std::vector<DatasetView> views;       // by category, then natural order of `relative`

    // True when every view has a non-empty instance.
    bool has_instances() const;
};

// Scans a dataset folder (see the layout above).
Dataset LoadDataset(const std::filesystem::path& root);

// Reads a list of views, one path a line relative to the list file's folder ('#' comments and
// blank lines ignored), as used by `--pool LIST`. The category of each view is the first
// component of its path relative to that folder, and instances follow the same rules as
// LoadDataset (instances.tsv beside the list, else the second-level folder). Views keep the
// order of the list. Errors: missing list (IoError), an empty list, a listed view that does
// not exist or is not a file io::IsCloudFile accepts, a duplicate, a list_file that is itself
// a view (InvalidInput).
Dataset LoadViewList(const std::filesystem::path& list_file);

// The dataset without the views whose `relative` is in `drop` (the views that failed to load,
// for --skip-bad-views): categories left without a view are removed and the others renumbered,
// keeping their order; instances are kept.
Dataset WithoutViews(const Dataset& dataset, const std::set<std::string>& drop);

// Natural-order comparison: digit runs compare by value ("a2" < "a10"), the rest bytewise.
bool NaturalLess(const std::string& a, const std::string& b);

}  // namespace oe3d::io
