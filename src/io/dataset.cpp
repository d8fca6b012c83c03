#include "oe3d/io/dataset.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <string_view>

#include "oe3d/core/error.h"
#include "oe3d/io/cloud_file.h"

namespace oe3d::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kInstancesFile = "instances.tsv";

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// Reads a text file line by line, without '\r' line ends; IoError when it cannot be opened.
std::vector<std::string> ReadLines(const fs::path& file) {
    std::ifstream in(file);
    if (!in) throw IoError(file.string() + ": cannot open");
    std::vector<std::string> lines;
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        lines.push_back(line);
    }
    if (in.bad()) throw IoError(file.string() + ": read failed");
    return lines;
}

std::string_view Trim(std::string_view text) {
    const auto blank = [](char c) { return c == ' ' || c == '\t'; };
    while (!text.empty() && blank(text.front())) text.remove_prefix(1);
    while (!text.empty() && blank(text.back())) text.remove_suffix(1);
    return text;
}

std::string Normalized(const std::string& relative) {
    return fs::path(relative).lexically_normal().generic_string();
}

// instances.tsv: view (relative to its folder) -> instance. Validates the lines, not the views.
std::map<std::string, std::string> ReadInstances(const fs::path& file) {
    std::map<std::string, std::string> instances;
    const auto lines = ReadLines(file);
    bool first = true;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        const std::string_view line = lines[i];
        const std::string where = file.string() + " line " + std::to_string(i + 1);
        if (Trim(line).empty() || Trim(line).front() == '#') continue;
        const std::size_t tab = line.find('\t');
        if (tab == std::string_view::npos || line.find('\t', tab + 1) != std::string_view::npos) {
            throw InvalidInput(where + ": expected 'view<TAB>instance'");
        }
        const std::string view(Trim(line.substr(0, tab)));
        const std::string instance(Trim(line.substr(tab + 1)));
        if (first && view == "view" && instance == "instance") {  // the column names
            first = false;
            continue;
        }
        first = false;
        if (view.empty() || instance.empty()) {
            throw InvalidInput(where + ": empty view or instance");
        }
        if (!instances.emplace(Normalized(view), instance).second) {
            throw InvalidInput(where + ": view " + view + " listed twice");
        }
    }
    return instances;
}

// The category (first folder) of a '/'-separated relative path, or "" for a file at the root.
std::string CategoryOf(const std::string& relative) {
    const std::size_t slash = relative.find('/');
    return slash == std::string::npos ? std::string() : relative.substr(0, slash);
}

// The second-level folder of <category>/<instance>/.../<view>, or "".
std::string FolderInstanceOf(const std::string& relative) {
    const std::size_t first = relative.find('/');
    const std::size_t second = relative.find('/', first + 1);
    if (first == std::string::npos || second == std::string::npos) return {};
    return relative.substr(first + 1, second - first - 1);
}

// Fills categories and category indices from the views' `relative`, in natural order.
void AssignCategories(Dataset& dataset) {
    std::set<std::string, decltype(&NaturalLess)> names(&NaturalLess);
    for (const auto& view : dataset.views) names.insert(CategoryOf(view.relative));
    dataset.categories.assign(names.begin(), names.end());
    for (auto& view : dataset.views) {
        const auto it = std::lower_bound(dataset.categories.begin(), dataset.categories.end(),
                                         CategoryOf(view.relative), NaturalLess);
        view.category = static_cast<int>(it - dataset.categories.begin());
    }
}

}  // namespace

bool NaturalLess(const std::string& a, const std::string& b) {
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (IsDigit(a[i]) && IsDigit(b[j])) {
            std::size_t ai = i, bj = j;
            while (ai < a.size() && a[ai] == '0') ++ai;  // leading zeros do not count
            while (bj < b.size() && b[bj] == '0') ++bj;
            std::size_t ae = ai, be = bj;
            while (ae < a.size() && IsDigit(a[ae])) ++ae;
            while (be < b.size() && IsDigit(b[be])) ++be;
            if (ae - ai != be - bj) return ae - ai < be - bj;
            const int order = a.compare(ai, ae - ai, b, bj, be - bj);
            if (order != 0) return order < 0;
            i = ae;
            j = be;
        } else {
            if (a[i] != b[j])
                return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
            ++i;
            ++j;
        }
    }
    if (i < a.size() || j < b.size()) return j < b.size() && i == a.size();
    return a < b;  // equal up to leading zeros: any total order
}

bool Dataset::has_instances() const {
    return !views.empty() && std::all_of(views.begin(), views.end(),
                                         [](const DatasetView& v) { return !v.instance.empty(); });
}

Dataset LoadDataset(const fs::path& root_in) {
    std::error_code error;
    if (!fs::exists(root_in, error)) throw IoError(root_in.string() + ": no such folder");
    if (!fs::is_directory(root_in, error)) throw IoError(root_in.string() + ": not a folder");
    Dataset dataset;
    dataset.root = fs::absolute(root_in).lexically_normal();
    const fs::path& root = dataset.root;

    fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, error);
    if (error) throw IoError(root_in.string() + ": cannot list: " + error.message());
    for (const fs::recursive_directory_iterator end; it != end; it.increment(error)) {
        if (error) throw IoError(root_in.string() + ": cannot list: " + error.message());
        const fs::path& path = it->path();
        if (path.filename().string().starts_with(".")) {  // hidden files and folders
            if (it->is_directory(error)) it.disable_recursion_pending();
            continue;
        }
        if (!it->is_regular_file(error) || !IsCloudFile(path)) continue;
        const std::string relative = path.lexically_relative(root).generic_string();
        if (CategoryOf(relative).empty()) continue;  // files directly in the root
        dataset.views.push_back(DatasetView{path, relative, -1, {}});
    }
    if (dataset.views.empty()) {
        throw InvalidInput(
            root_in.string() +
            ": no .pcd, .ply or _depthcrop.png views in <category>/ folders (empty dataset)");
    }

    const fs::path tsv = root / kInstancesFile;
    if (fs::exists(tsv, error)) {
        auto instances = ReadInstances(tsv);
        std::size_t unlisted = 0;
        std::string first_unlisted;
        for (auto& view : dataset.views) {
            const auto found = instances.find(view.relative);
            if (found == instances.end()) {
                if (unlisted++ == 0) first_unlisted = view.relative;
                continue;
            }
            view.instance = std::move(found->second);
            instances.erase(found);
        }
        if (!instances.empty()) {
            throw InvalidInput(
                tsv.string() + ": view " + instances.begin()->first + " does not exist" +
                (instances.size() > 1 ? " (and " + std::to_string(instances.size() - 1) + " more)"
                                      : std::string()));
        }
        if (unlisted > 0) {
            throw InvalidInput(tsv.string() + ": does not list view " + first_unlisted +
                               (unlisted > 1 ? " (and " + std::to_string(unlisted - 1) + " more)"
                                             : std::string()));
        }
    } else {
        for (auto& view : dataset.views) view.instance = FolderInstanceOf(view.relative);
    }

    AssignCategories(dataset);
    std::sort(dataset.views.begin(), dataset.views.end(),
              [](const DatasetView& a, const DatasetView& b) {
                  if (a.category != b.category) return a.category < b.category;
                  return NaturalLess(a.relative, b.relative);
              });
    return dataset;
}

Dataset WithoutViews(const Dataset& dataset, const std::set<std::string>& drop) {
    Dataset out;
    out.root = dataset.root;
    std::vector<int> renumbered(dataset.categories.size(), -1);
    for (const auto& view : dataset.views) {
        if (drop.count(view.relative) != 0) continue;
        const auto c = static_cast<std::size_t>(view.category);
        if (renumbered[c] < 0) renumbered[c] = 0;  // kept; numbered below
        out.views.push_back(view);
    }
    for (std::size_t c = 0; c < dataset.categories.size(); ++c) {
        if (renumbered[c] < 0) continue;
        renumbered[c] = static_cast<int>(out.categories.size());
        out.categories.push_back(dataset.categories[c]);
    }
    for (auto& view : out.views)
        view.category = renumbered[static_cast<std::size_t>(view.category)];
    return out;
}

Dataset LoadViewList(const fs::path& list_file) {
    std::error_code error;
    if (!fs::is_regular_file(list_file, error)) {
        throw IoError(list_file.string() + ": no such file");
    }
    if (IsCloudFile(list_file)) {
        throw InvalidInput(list_file.string() +
                           ": a single view, not a view list (a text file of view paths, one "
                           "per line) or a dataset folder");
    }
    Dataset dataset;
    dataset.root = fs::absolute(list_file).lexically_normal().parent_path();
    const fs::path& root = dataset.root;
    const auto lines = ReadLines(list_file);
    std::set<std::string> seen;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        const std::string_view line = Trim(lines[i]);
        if (line.empty() || line.front() == '#') continue;
        const std::string where = list_file.string() + " line " + std::to_string(i + 1);
        const fs::path path = (root / fs::path(line)).lexically_normal();
        const std::string relative = path.lexically_relative(root).generic_string();
        if (relative.empty() || relative.starts_with("..")) {
            throw InvalidInput(where + ": view " + std::string(line) +
                               " is outside the list's folder");
        }
        if (CategoryOf(relative).empty()) {
            throw InvalidInput(where + ": view " + std::string(line) +
                               " is not inside a category folder");
        }
        if (!IsCloudFile(path)) {
            throw InvalidInput(where + ": " + std::string(line) +
                               " is not a .pcd, .ply or _depthcrop.png file");
        }
        if (!fs::is_regular_file(path, error)) {
            throw InvalidInput(where + ": view " + std::string(line) + " does not exist");
        }
        if (!seen.insert(relative).second) {
            throw InvalidInput(where + ": view " + std::string(line) + " listed twice");
        }
        dataset.views.push_back(DatasetView{path, relative, -1, {}});
    }
    if (dataset.views.empty()) throw InvalidInput(list_file.string() + ": lists no views");

    const fs::path tsv = root / kInstancesFile;
    if (fs::exists(tsv, error)) {
        const auto instances = ReadInstances(tsv);
        for (auto& view : dataset.views) {
            const auto found = instances.find(view.relative);
            if (found == instances.end()) {
                throw InvalidInput(tsv.string() + ": does not list view " + view.relative);
            }
            view.instance = found->second;
        }
    } else {
        for (auto& view : dataset.views) view.instance = FolderInstanceOf(view.relative);
    }
    AssignCategories(dataset);
    return dataset;
}

}  // namespace oe3d::io
