#include "oe3d/representation/method.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>
#include <utility>

#include "methods.h"
#include "oe3d/core/error.h"
#include "oe3d/core/text.h"
#include "oe3d/representation/distance.h"

namespace oe3d::representation {
namespace {

[[noreturn]] void Bad(std::string_view field, const std::string& problem) {
    throw InvalidArgument("method parameter " + std::string(field) + ": " + problem);
}

template <typename T>
T Number(std::string_view field, std::string_view text) {
    return ParseNumber<T>("method parameter " + std::string(field), text);
}

const char* TopicAssignmentName(TopicAssignment assignment) {
    return assignment == TopicAssignment::kNearestTopicVector ? "nearest-topic" : "most-probable";
}

// Each DictionaryUpdate and its name in Fields() and Set(), in the enum's order.
constexpr std::pair<DictionaryUpdate, const char*> kDictionaryUpdates[] = {
    {DictionaryUpdate::kRecluster, "recluster"},
    {DictionaryUpdate::kSequential, "sequential"},
    {DictionaryUpdate::kSummary, "summary"},
    {DictionaryUpdate::kBounded, "bounded"},
};

const char* DictionaryUpdateName(DictionaryUpdate update) {
    for (const auto& [rule, name] : kDictionaryUpdates) {
        if (rule == update) return name;
    }
    return "?";
}

const char* LocalLdaSpaceName(LocalLdaSpace space) {
    switch (space) {
        case LocalLdaSpace::kTopicVectors:
            return "topic-vectors";
        case LocalLdaSpace::kProportions:
            return "proportions";
        case LocalLdaSpace::kWords:
            return "words";
    }
    return "topic-vectors";
}

}  // namespace

void MethodParams::Validate() const {
    (void)NeedsPool(method);  // InvalidArgument naming the known methods for an unknown one
    constexpr int kMaxWords = 100000;
    if (shared_words < 1 || shared_words > kMaxWords) Bad("shared_words", "must be in 1..100000");
    if (topics < 1 || topics > 10000) Bad("topics", "must be in 1..10000");
    if (specific_words < 1 || specific_words > kMaxWords) {
        Bad("specific_words", "must be in 1..100000");
    }
    if (!(alpha > 0.0) || !std::isfinite(alpha)) Bad("alpha", "must be a finite number > 0");
    if (!(beta > 0.0) || !std::isfinite(beta)) Bad("beta", "must be a finite number > 0");
    if (gibbs_iterations < 1 || gibbs_iterations > 100000) {
        Bad("gibbs_iterations", "must be in 1..100000");
    }
    if (rejuvenation_tokens < 0) Bad("rejuvenation_tokens", "must be >= 0");
    if (!(specific_weight >= 0.0 && specific_weight <= 1.0)) {
        Bad("specific_weight", "must be in [0, 1]");
    }
    if (kmeans_iterations < 1 || kmeans_iterations > 100000) {
        Bad("kmeans_iterations", "must be in 1..100000");
    }
    if (threads < 0) Bad("threads", "must be >= 0 (0 = every core)");
    if (specific_neighbours < 1 || specific_neighbours > 1000) {
        Bad("specific_neighbours", "must be in 1..1000");
    }
    if (recluster_features < 1) Bad("recluster_features", "must be at least 1");
}

std::vector<std::pair<std::string, std::string>> MethodParams::Fields() const {
    return {
        {"method", method},
        {"shared_words", std::to_string(shared_words)},
        {"topics", std::to_string(topics)},
        {"specific_words", std::to_string(specific_words)},
        {"alpha", NumberText(alpha)},
        {"beta", NumberText(beta)},
        {"gibbs_iterations", std::to_string(gibbs_iterations)},
        {"rejuvenation_tokens", std::to_string(rejuvenation_tokens)},
        {"specific_weight", NumberText(specific_weight)},
        {"topic_assignment", TopicAssignmentName(topic_assignment)},
        {"dictionary_update", DictionaryUpdateName(dictionary_update)},
        {"recluster_features", std::to_string(recluster_features)},
        {"distance", DistanceKindName(distance)},
        {"kmeans_iterations", std::to_string(kmeans_iterations)},
        {"seed", std::to_string(seed)},
        {"threads", std::to_string(threads)},
        {"specific_neighbours", std::to_string(specific_neighbours)},
        {"bow_shared_half", bow_shared_half ? "true" : "false"},
        {"local_space", LocalLdaSpaceName(local_space)},
    };
}

void MethodParams::Set(std::string_view name, std::string_view value) {
    if (name == "method") {
        method = std::string(value);
    } else if (name == "shared_words") {
        shared_words = Number<int>(name, value);
    } else if (name == "topics") {
        topics = Number<int>(name, value);
    } else if (name == "specific_words") {
        specific_words = Number<int>(name, value);
    } else if (name == "alpha") {
        alpha = Number<double>(name, value);
    } else if (name == "beta") {
        beta = Number<double>(name, value);
    } else if (name == "gibbs_iterations") {
        gibbs_iterations = Number<int>(name, value);
    } else if (name == "rejuvenation_tokens") {
        rejuvenation_tokens = Number<int>(name, value);
    } else if (name == "specific_weight") {
        specific_weight = Number<double>(name, value);
    } else if (name == "topic_assignment") {
        if (value == "nearest-topic") {
            topic_assignment = TopicAssignment::kNearestTopicVector;
        } else if (value == "most-probable") {
            topic_assignment = TopicAssignment::kMostProbableTopic;
        } else {
            Bad(name, Quoted(value) + " is not nearest-topic or most-probable");
        }
    } else if (name == "dictionary_update") {
        const auto* known =
            std::find_if(std::begin(kDictionaryUpdates), std::end(kDictionaryUpdates),
                         [&](const auto& entry) { return value == entry.second; });
        if (known == std::end(kDictionaryUpdates)) {
            Bad(name, Quoted(value) + " is not recluster, sequential, summary or bounded");
        }
        dictionary_update = known->first;
    } else if (name == "recluster_features") {
        recluster_features = Number<std::int64_t>(name, value);
    } else if (name == "distance") {
        distance = ParseDistanceKind(value);
    } else if (name == "kmeans_iterations") {
        kmeans_iterations = Number<int>(name, value);
    } else if (name == "seed") {
        seed = Number<std::uint64_t>(name, value);
    } else if (name == "threads") {
        threads = Number<int>(name, value);
    } else if (name == "specific_neighbours") {
        specific_neighbours = Number<int>(name, value);
    } else if (name == "bow_shared_half") {
        if (value != "true" && value != "false") Bad(name, Quoted(value) + " is not true or false");
        bow_shared_half = value == "true";
    } else if (name == "local_space") {
        if (value == "topic-vectors") {
            local_space = LocalLdaSpace::kTopicVectors;
        } else if (value == "proportions") {
            local_space = LocalLdaSpace::kProportions;
        } else if (value == "words") {
            local_space = LocalLdaSpace::kWords;
        } else {
            Bad(name, Quoted(value) + " is not topic-vectors, proportions or words");
        }
    } else {
        Bad(name, "no such parameter");
    }
}

MethodParams MethodParams::RecordBase() {
    MethodParams params;
    params.local_space = LocalLdaSpace::kProportions;  // records before local_space existed
    return params;
}

namespace {

// The factory: one row per method.
struct MethodEntry {
    const char* name;
    bool needs_pool;  // a shared dictionary clustered from the pool
    bool reads_esf;
    // The MethodParams fields it reads beside "method" and "threads" (UsesParameter).
    std::vector<std::string_view> fields;
    std::unique_ptr<Method> (*create)(const MethodParams& params, const FeatureMatrix* pool);
};

using Names = std::vector<std::string_view>;

Names operator+(Names a, const Names& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

// The fields of the methods over shared words (the dictionary), and of their topic models.
const Names kWords = {"shared_words", "kmeans_iterations", "seed", "distance"};
const Names kTopics = {"topics", "alpha", "beta", "gibbs_iterations", "rejuvenation_tokens"};

const std::vector<MethodEntry>& Entries() {
    static const std::vector<MethodEntry> entries = {
        {"bow", true, false, kWords, detail::CreateBow},
        {"lda", true, false, kWords + kTopics, detail::CreateLda},
        {"local-lda", true, false, kWords + kTopics + Names{"local_space", "specific_neighbours"},
         detail::CreateLocalLda},
        {"generic", true, false, kWords + kTopics + Names{"topic_assignment"},
         detail::CreateGeneric},
        {"hybrid", true, false,
         kWords + kTopics +
             Names{"topic_assignment", "specific_words", "specific_weight", "dictionary_update",
                   "recluster_features", "specific_neighbours", "bow_shared_half"},
         detail::CreateHybrid},
        {"race", false, false, {}, detail::CreateRace},
        {"esf", false, true, {"distance"}, detail::CreateEsf},
    };
    return entries;
}

const MethodEntry& Entry(std::string_view method) {
    for (const auto& entry : Entries()) {
        if (entry.name == method) return entry;
    }
    std::string known;
    for (const auto& entry : Entries())
        known += (known.empty() ? "" : ", ") + std::string(entry.name);
    throw InvalidArgument("method parameter method: unknown method " + Quoted(method) + " (" +
                          known + ")");
}

bool IsField(std::string_view field) {
    for (const auto& [name, value] : MethodParams().Fields()) {
        if (name == field) return true;
    }
    return false;
}

}  // namespace

std::vector<std::string> MethodNames() {
    std::vector<std::string> names;
    for (const auto& entry : Entries()) names.emplace_back(entry.name);
    return names;
}

bool NeedsPool(std::string_view method) { return Entry(method).needs_pool; }

bool ReadsEsf(std::string_view method) { return Entry(method).reads_esf; }

bool UsesParameter(std::string_view method, std::string_view field) {
    const MethodEntry& entry = Entry(method);
    if (!IsField(field)) {
        throw InvalidArgument("method parameter " + std::string(field) + ": no such parameter");
    }
    if (field == "method" || field == "threads") return true;
    return std::find(entry.fields.begin(), entry.fields.end(), field) != entry.fields.end();
}

std::vector<std::string> MethodsUsing(std::string_view field) {
    std::vector<std::string> methods;
    for (const auto& entry : Entries()) {
        if (UsesParameter(entry.name, field)) methods.emplace_back(entry.name);
    }
    return methods;
}

std::unique_ptr<Method> CreateMethod(const MethodParams& params, const FeatureMatrix& pool) {
    params.Validate();
    const MethodEntry& entry = Entry(params.method);
    if (!entry.needs_pool) return entry.create(params, nullptr);
    if (pool.rows() < params.shared_words) {
        throw InvalidInput("method " + params.method + ": the pool has " +
                           std::to_string(pool.rows()) + " spin images, fewer than the " +
                           std::to_string(params.shared_words) + " shared words");
    }
    if (!pool.allFinite()) throw InvalidInput("method " + params.method + ": pool is not finite");
    return entry.create(params, &pool);
}

std::unique_ptr<Method> CreateEmptyMethod(const MethodParams& params) {
    params.Validate();
    return Entry(params.method).create(params, nullptr);
}

FeatureMatrix StackPool(std::span<const features::ViewFeatures> views,
                        std::span<const std::size_t> indices) {
    auto view_at = [&](std::size_t k) -> const FeatureMatrix& {
        return views[indices.empty() ? k : indices[k]].spin_images;
    };
    const std::size_t count = indices.empty() ? views.size() : indices.size();
    Eigen::Index rows = 0;
    Eigen::Index cols = 0;
    for (std::size_t k = 0; k < count; ++k) {
        const FeatureMatrix& spins = view_at(k);
        if (spins.rows() == 0) continue;
        if (cols != 0 && spins.cols() != cols) {
            throw InvalidInput("pool: spin images of " + std::to_string(spins.cols()) + " and of " +
                               std::to_string(cols) + " bins");
        }
        cols = spins.cols();
        rows += spins.rows();
    }
    FeatureMatrix pool(rows, cols);
    Eigen::Index at = 0;
    for (std::size_t k = 0; k < count; ++k) {
        const FeatureMatrix& spins = view_at(k);
        if (spins.rows() == 0) continue;
        pool.middleRows(at, spins.rows()) = spins;
        at += spins.rows();
    }
    return pool;
}

namespace detail {

int CheckSpinImages(std::string_view method, std::span<const features::ViewFeatures> views,
                    int bins) {
    int width = bins;
    for (const auto& view : views) {
        const FeatureMatrix& spins = view.spin_images;
        if (width <= 0) width = static_cast<int>(spins.cols());
        if (spins.cols() != width) {
            throw InvalidInput("method " + std::string(method) + ": a view has " +
                               std::to_string(spins.cols()) + " bins per spin image, expected " +
                               std::to_string(width));
        }
        if (!spins.allFinite()) {
            throw InvalidInput("method " + std::string(method) + ": a view is not finite");
        }
    }
    return width;
}

void CheckTarget(std::string_view method, const features::ViewFeatures& target, int bins) {
    const FeatureMatrix& spins = target.spin_images;
    if (bins >= 0 && spins.rows() > 0 && spins.cols() != bins) {
        throw InvalidInput("method " + std::string(method) + ": target has " +
                           std::to_string(spins.cols()) + " bins per spin image, expected " +
                           std::to_string(bins));
    }
    if (!spins.allFinite()) {
        throw InvalidInput("method " + std::string(method) + ": target is not finite");
    }
}

void CheckCategory(std::string_view method, int category, int num_categories) {
    if (category < 0 || category >= num_categories) {
        throw InvalidArgument("method " + std::string(method) + ": category " +
                              std::to_string(category) + " out of range 0.." +
                              std::to_string(num_categories - 1));
    }
}

}  // namespace detail

// The base class: the instance store and the restore-without-features protocol.

int Method::NumInstances(int category) const {
    detail::CheckCategory(name(), category, NumCategories());
    return static_cast<int>(instances_[category].size());
}

const features::ViewFeatures& Method::Instance(int category, int instance) const {
    detail::CheckCategory(name(), category, NumCategories());
    if (instance < 0 || instance >= NumInstances(category)) {
        throw InvalidArgument("method " + std::string(name()) + ": instance " +
                              std::to_string(instance) + " out of range");
    }
    if (instance < missing_[category]) RequireFeatures(category, "Instance");
    return instances_[category][instance];
}

void Method::AddInstances(int category, std::span<const features::ViewFeatures> views) {
    if (category < 0 || category > NumCategories()) {
        throw InvalidArgument("method " + std::string(name()) + ": category " +
                              std::to_string(category) + " out of range 0.." +
                              std::to_string(NumCategories()));
    }
    for (const int needed : ReadsToLearn(category)) RequireFeatures(needed, "AddInstances");
    if (views.empty()) throw InvalidArgument("method " + std::string(name()) + ": no views to add");
    Learn(category, views);
    if (category == NumCategories()) {
        instances_.emplace_back();
        missing_.push_back(0);
    }
    instances_[category].insert(instances_[category].end(), views.begin(), views.end());
}

void Method::RemoveCategory(int category) {
    RequireFeatures("RemoveCategory");
    detail::CheckCategory(name(), category, NumCategories());
    Unlearn(category);
    instances_.erase(instances_.begin() + category);
    missing_.erase(missing_.begin() + category);
}

void Method::UpdateTopics() {
    RequireFeatures("UpdateTopics");
    Relearn();
}

void Method::Load(ByteReader& in, std::vector<std::vector<features::ViewFeatures>> instances) {
    instances_ = std::move(instances);
    missing_.assign(instances_.size(), 0);
    LoadState(in);
}

bool Method::LoadWithoutFeatures(ByteReader& state, ByteReader& caches,
                                 std::span<const int> counts) {
    return LoadWithoutFeatures(
        state, [&caches]() -> ByteReader& { return caches; }, counts);
}

bool Method::LoadWithoutFeatures(ByteReader& state, const CachesSource& caches,
                                 std::span<const int> counts) {
    if (!LoadDerived(state, caches, counts)) return false;
    instances_.assign(counts.size(), {});
    missing_.assign(counts.begin(), counts.end());
    for (std::size_t c = 0; c < counts.size(); ++c) instances_[c].resize(counts[c]);
    return true;
}

void Method::AttachFeatures(std::vector<std::vector<features::ViewFeatures>> instances) {
    if (HasFeatures()) {
        throw FeaturesNotAttached("method " + std::string(name()) +
                                  ": features attached to a method that has them");
    }
    bool same = instances.size() == instances_.size();
    for (std::size_t c = 0; same && c < instances.size(); ++c) {
        same = instances[c].size() == instances_[c].size();
        for (int i = 0; same && i < missing_[c]; ++i) same = Fits(instances[c][i]);
    }
    if (!same) {
        throw InvalidArgument("method " + std::string(name()) +
                              ": features of other instances than the restored state's");
    }
    for (std::size_t c = 0; c < instances.size(); ++c) {
        std::move(instances[c].begin(), instances[c].begin() + missing_[c], instances_[c].begin());
        missing_[c] = 0;
    }
}

void Method::AttachFeatures(int category, std::vector<features::ViewFeatures> views) {
    detail::CheckCategory(name(), category, NumCategories());
    if (missing_[category] == 0) {
        throw FeaturesNotAttached("method " + std::string(name()) + ": features attached to " +
                                  "category " + std::to_string(category) + ", which has them");
    }
    bool same = views.size() == static_cast<std::size_t>(missing_[category]);
    for (std::size_t i = 0; same && i < views.size(); ++i) same = Fits(views[i]);
    if (!same) {
        throw InvalidArgument("method " + std::string(name()) +
                              ": features of other instances than the restored state's");
    }
    std::move(views.begin(), views.end(), instances_[category].begin());
    missing_[category] = 0;
}

bool Method::HasFeatures() const {
    return std::all_of(missing_.begin(), missing_.end(), [](int m) { return m == 0; });
}

bool Method::HasFeatures(int category) const {
    detail::CheckCategory(name(), category, NumCategories());
    return missing_[category] == 0;
}

std::vector<int> Method::FeaturesNeededToAdd(int category) const {
    if (category < 0 || category > NumCategories()) {
        throw InvalidArgument("method " + std::string(name()) + ": category " +
                              std::to_string(category) + " out of range 0.." +
                              std::to_string(NumCategories()));
    }
    return ReadsToLearn(category);
}

std::vector<int> Method::ReadsToLearn(int /*category*/) const {
    std::vector<int> all(static_cast<std::size_t>(NumCategories()));
    for (int c = 0; c < NumCategories(); ++c) all[c] = c;
    return all;
}

std::vector<double> Method::PairDistances(int category,
                                          std::span<const std::pair<int, int>> pairs) const {
    detail::CheckCategory(name(), category, NumCategories());
    const int count = NumInstances(category);
    for (const auto& [i, j] : pairs) {
        if (i < 0 || j < 0 || i >= count || j >= count) {
            throw InvalidArgument("method " + std::string(name()) + ": pair out of range");
        }
    }
    std::vector<double> out(pairs.size());
    if (ComparesStored()) {
        StoredPairDistances(category, pairs, out);
        return out;
    }
    RequireFeatures(category, "PairDistances");
    // One Compare per distinct first instance (pairs sharing it are usually adjacent).
    for (std::size_t p = 0; p < pairs.size();) {
        const int i = pairs[p].first;
        const auto all = Compare(instances_[category][i]);
        for (; p < pairs.size() && pairs[p].first == i; ++p) {
            out[p] = all[category][pairs[p].second];
        }
    }
    return out;
}

void Method::RequireFeatures(const char* call) const {
    if (!HasFeatures()) {
        throw FeaturesNotAttached("method " + std::string(name()) + ": " + call +
                                  " needs the instances' features, and the method was restored "
                                  "without them (AttachFeatures first)");
    }
}

void Method::RequireFeatures(int category, const char* call) const {
    if (missing_[category] != 0) {
        throw FeaturesNotAttached("method " + std::string(name()) + ": " + call +
                                  " needs the features of category " + std::to_string(category) +
                                  ", and the method was restored without them (AttachFeatures "
                                  "first)");
    }
}

}  // namespace oe3d::representation
