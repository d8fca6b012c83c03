#include "oe3d/evaluation/dataset_views.h"

#include <map>

#include "oe3d/io/cloud_file.h"

namespace oe3d::evaluation {

LabelledSet FromDataset(const io::Dataset& dataset) {
    LabelledSet set;
    set.category_names = dataset.categories;
    const bool instances = dataset.has_instances();
    std::map<std::string, int> instance_ids;
    for (const auto& view : dataset.views) {
        set.category.push_back(view.category);
        set.files.push_back(view.path);
        if (!instances) {
            set.instance.push_back(kNoInstance);
            continue;
        }
        auto [it, inserted] =
            instance_ids.emplace(view.instance, static_cast<int>(set.instance_names.size()));
        if (inserted) set.instance_names.push_back(view.instance);
        set.instance.push_back(it->second);
    }
    set.Validate(dataset.root.string());
    return set;
}

ComputeFeatures PipelineFeatures(const features::FeatureParams& params) {
    features::FeatureParams one_thread = params;
    one_thread.threads = 1;
    return [one_thread](const std::filesystem::path& file) {
        return features::ExtractFeatures(io::LoadCloud(file), one_thread);
    };
}

}  // namespace oe3d::evaluation
