// The evaluation's view of a dataset: one entry per object view, with its category and (when
// the dataset says so) the physical object instance it shows. Built from io's dataset listing
// by the command line, or by hand in tests.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace oe3d::evaluation {

inline constexpr int kNoInstance = -1;

// Data contract: categories and instances are dense indices into the name lists; every vector
// indexed by view (category, instance, files) has the same length. files may be empty for
// sets made in memory (tests); instance is kNoInstance for every view of a set without
// instances.
struct LabelledSet {
    std::vector<std::string> category_names;   // sorted, unique
    std::vector<std::string> instance_names;   // unique; empty when the set has no instances
    std::vector<int> category;                 // per view, index into category_names
    std::vector<int> instance;                 // per view, index into instance_names or kNoInstance
    std::vector<std::filesystem::path> files;  // per view (or empty)

    std::size_t size() const { return category.size(); }
    int NumCategories() const { return static_cast<int>(category_names.size()); }
    bool has_instances() const { return !instance_names.empty(); }
    // Throws InvalidInput naming `what` when the vectors disagree or an index is out of range.
    void Validate(const std::string& what) const;
};

}  // namespace oe3d::evaluation
