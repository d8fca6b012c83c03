#include "oe3d/scene/recognition.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"

namespace oe3d::scene {
namespace {

std::string_view Trim(std::string_view text) {
    while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
    while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
    return text;
}

bool ParseInt(std::string_view text, int& value) {
    if (text.empty()) return false;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    return error == std::errc() && end == text.data() + text.size();
}

double BoxDistance(const ImageBox& box, int col, int row) {
    const double dx = std::max({box.col_min - col, 0, col - box.col_max});
    const double dy = std::max({box.row_min - row, 0, row - box.row_max});
    return std::sqrt(dx * dx + dy * dy);
}

}  // namespace

std::vector<features::ViewFeatures> ObjectFeatures(const Segmentation& segmentation,
                                                   const features::FeatureParams& params,
                                                   int threads) {
    params.Validate();
    features::FeatureParams one = params;
    one.threads = 1;
    std::vector<features::ViewFeatures> result(segmentation.objects.size());
    ParallelForDynamic(result.size(), threads, [&](std::size_t o) {
        const auto& cloud = segmentation.objects[o].cloud;
        if (cloud.size() < static_cast<std::size_t>(one.min_points)) return;
        result[o] = features::ExtractFeatures(cloud, one);
    });
    return result;
}

std::vector<ObjectAnswer> RecognizeObjects(const Segmentation& segmentation,
                                           const learning::Agent& agent,
                                           const features::FeatureParams& params, int threads) {
    params.Validate();
    features::FeatureParams one = params;
    one.threads = 1;
    std::vector<ObjectAnswer> result(segmentation.objects.size());
    ParallelForDynamic(result.size(), threads, [&](std::size_t o) {
        const auto& cloud = segmentation.objects[o].cloud;
        if (cloud.size() < static_cast<std::size_t>(one.min_points)) return;
        result[o].features = features::ExtractFeatures(cloud, one);
        result[o].recognition = agent.Recognize(result[o].features);
    });
    return result;
}

UnknownRule::UnknownRule(const learning::Agent& agent, double threshold) : threshold_(threshold) {
    if (!(threshold >= 0.0) || !std::isfinite(threshold)) {
        throw InvalidArgument("unknown threshold must be a finite number >= 0, got " +
                              std::to_string(threshold));
    }
    if (threshold == 0.0) return;
    // The agent's own spreads: its distances, colour channel included, on their own scale.
    names_ = agent.Categories();
    all_spreads_ = agent.CategorySpreads();
    for (std::size_t c = 0; c < names_.size(); ++c) {
        if (agent.InstanceCount(names_[c]) >= 2) spreads_[names_[c]] = all_spreads_[c];
    }
}

double UnknownRule::Normalised(const learning::Recognition& recognition) const {
    if (recognition.ranking.empty()) return 0.0;
    const auto it = std::find(names_.begin(), names_.end(), recognition.ranking.front().category);
    if (it == names_.end()) return 0.0;
    return learning::NormalisedDistance(recognition.ranking.front().distance,
                                        static_cast<std::size_t>(it - names_.begin()),
                                        all_spreads_);
}

learning::Recognition UnknownRule::Apply(learning::Recognition recognition) const {
    if (threshold_ > 0.0 && !recognition.ranking.empty() && Normalised(recognition) > threshold_) {
        recognition.category = learning::kUnknown;
    }
    return recognition;
}

std::map<int, std::string> ResolveLabels(std::string_view text, const Segmentation& segmentation) {
    std::map<int, std::string> labels;
    const int objects = static_cast<int>(segmentation.objects.size());
    std::size_t begin = 0;
    while (begin <= text.size()) {
        const std::size_t end = std::min(text.find(',', begin), text.size());
        const std::string_view item = Trim(text.substr(begin, end - begin));
        begin = end + 1;
        if (item.empty()) continue;
        const std::size_t equals = item.find('=');
        if (equals == std::string_view::npos) {
            throw InvalidArgument("--labels '" + std::string(item) +
                                  "': expected INDEX=CATEGORY or COLxROW=CATEGORY");
        }
        const std::string_view where = Trim(item.substr(0, equals));
        const std::string name(Trim(item.substr(equals + 1)));
        if (name.empty() || name == learning::kUnknown) {
            throw InvalidArgument("--labels '" + std::string(item) + "': '" + name +
                                  "' cannot be a category name");
        }
        int object = -1;
        const std::size_t x = where.find('x');
        if (x == std::string_view::npos) {
            if (!ParseInt(where, object) || object < 0 || object >= objects) {
                throw InvalidArgument("--labels '" + std::string(item) + "': no object " +
                                      std::string(where) + " (the scene has " +
                                      std::to_string(objects) + " objects)");
            }
        } else {
            int col = 0;
            int row = 0;
            if (!ParseInt(where.substr(0, x), col) || !ParseInt(where.substr(x + 1), row)) {
                throw InvalidArgument("--labels '" + std::string(item) +
                                      "': expected a pixel as COLxROW, e.g. 320x240");
            }
            // The smallest box containing the pixel, else the nearest box.
            double best_distance = std::numeric_limits<double>::infinity();
            long best_area = std::numeric_limits<long>::max();
            for (int o = 0; o < objects; ++o) {
                const auto& box = segmentation.objects[static_cast<std::size_t>(o)].box;
                if (!box) {
                    throw InvalidArgument("--labels '" + std::string(item) +
                                          "': pixel positions need an organized scene");
                }
                const double distance = BoxDistance(*box, col, row);
                const long area = static_cast<long>(box->col_max - box->col_min + 1) *
                                  (box->row_max - box->row_min + 1);
                if (distance < best_distance || (distance == best_distance && area < best_area)) {
                    best_distance = distance;
                    best_area = area;
                    object = o;
                }
            }
            if (object < 0) {
                throw InvalidArgument("--labels '" + std::string(item) +
                                      "': the scene has no objects");
            }
        }
        const auto [it, inserted] = labels.emplace(object, name);
        if (!inserted && it->second != name) {
            throw InvalidArgument("--labels: object " + std::to_string(object) + " named both '" +
                                  it->second + "' and '" + name + "'");
        }
    }
    if (labels.empty()) throw InvalidArgument("--labels: no labels given");
    return labels;
}

}  // namespace oe3d::scene
