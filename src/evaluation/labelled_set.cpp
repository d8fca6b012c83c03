#include "oe3d/evaluation/labelled_set.h"

#include "oe3d/core/error.h"

namespace oe3d::evaluation {

void LabelledSet::Validate(const std::string& what) const {
    if (instance.size() != category.size()) {
        throw InvalidInput(what + ": " + std::to_string(category.size()) + " categories but " +
                           std::to_string(instance.size()) + " instance labels");
    }
    if (!files.empty() && files.size() != category.size()) {
        throw InvalidInput(what + ": " + std::to_string(category.size()) + " views but " +
                           std::to_string(files.size()) + " files");
    }
    for (std::size_t v = 0; v < category.size(); ++v) {
        if (category[v] < 0 || category[v] >= NumCategories()) {
            throw InvalidInput(what + ": view " + std::to_string(v) + " has category index " +
                               std::to_string(category[v]) + " out of range");
        }
        const int instances = static_cast<int>(instance_names.size());
        if (instance[v] != kNoInstance && (instance[v] < 0 || instance[v] >= instances)) {
            throw InvalidInput(what + ": view " + std::to_string(v) + " has instance index " +
                               std::to_string(instance[v]) + " out of range");
        }
    }
}

}  // namespace oe3d::evaluation
