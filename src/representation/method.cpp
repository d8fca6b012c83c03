#include "oe3d/representation/method.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>
#include <utility>

#include "core/param_table.h"
#include "enum_names.h"
#include "methods.h"
#include "oe3d/core/error.h"
#include "oe3d/core/text.h"
#include "oe3d/representation/distance.h"

namespace oe3d::representation {
namespace {

// Which methods read a MethodParams field (UsesParameter): every method, the methods of a kind
// (as their factory row says), and any named beside them.
struct Readers {
    enum Kind : unsigned { kNamed = 0, kEvery = 1, kWords = 2, kTopics = 4 };
    unsigned kinds = kNamed;
    std::vector<std::string_view> methods{};
};

// The factory: one row per method.
struct MethodEntry {
    const char* name;
    // Over shared words: a shared dictionary clustered from the pool (and the kWords fields).
    bool needs_pool;
    bool has_topics;  // learns topic models (the kTopics fields)
    bool reads_esf;
    std::unique_ptr<Method> (*create)(const MethodParams& params, const FeatureMatrix* pool);
};

const std::vector<MethodEntry>& Entries() {
    static const std::vector<MethodEntry> entries = {
        {"bow", true, false, false, detail::CreateBow},
        {"lda", true, true, false, detail::CreateLda},
        {"local-lda", true, true, false, detail::CreateLocalLda},
        {"generic", true, true, false, detail::CreateGeneric},
        {"hybrid", true, true, false, detail::CreateHybrid},
        {"race", false, false, false, detail::CreateRace},
        {"esf", false, false, true, detail::CreateEsf},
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

bool Reads(const MethodEntry& entry, const Readers& readers) {
    if ((readers.kinds & Readers::kEvery) != 0) return true;
    if ((readers.kinds & Readers::kWords) != 0 && entry.needs_pool) return true;
    if ((readers.kinds & Readers::kTopics) != 0 && entry.has_topics) return true;
    return std::find(readers.methods.begin(), readers.methods.end(), entry.name) !=
           readers.methods.end();
}

using M = MethodParams;
using oe3d::detail::AtLeast;
using oe3d::detail::Choice;
using oe3d::detail::EnumName;
using oe3d::detail::InRange;
using oe3d::detail::Number;
using oe3d::detail::ParamTable;
using oe3d::detail::Rule;
using oe3d::detail::Text;

constexpr int kMaxWords = 100000;
const Rule<double> kPositive = {[](double v) { return v > 0.0 && std::isfinite(v); },
                                "must be a finite number > 0"};

constexpr EnumName<TopicAssignment> kTopicAssignments[] = {
    {TopicAssignment::kNearestTopicVector, "nearest-topic"},
    {TopicAssignment::kMostProbableTopic, "most-probable"},
};
constexpr EnumName<DictionaryUpdate> kDictionaryUpdates[] = {
    {DictionaryUpdate::kRecluster, "recluster"},
    {DictionaryUpdate::kSequential, "sequential"},
    {DictionaryUpdate::kSummary, "summary"},
    {DictionaryUpdate::kBounded, "bounded"},
};
constexpr EnumName<LocalLdaSpace> kLocalSpaces[] = {
    {LocalLdaSpace::kTopicVectors, "topic-vectors"},
    {LocalLdaSpace::kProportions, "proportions"},
    {LocalLdaSpace::kWords, "words"},
};

// Every field of MethodParams, in the order Fields() records them, with the methods that read
// it. The method name is checked against the factory (naming the known methods).
const ParamTable<MethodParams, Readers>& Table() {
    using R = Readers;
    static const ParamTable<MethodParams, Readers> table(
        "method parameter",
        {
            Text<M, Readers>("method", &M::method,
                             [](const M& p, const std::string&) { (void)Entry(p.method); },
                             {R::kEvery}),
            Number("shared_words", &M::shared_words, InRange(1, kMaxWords), R{R::kWords}),
            Number("topics", &M::topics, InRange(1, 10000), R{R::kTopics}),
            Number("specific_words", &M::specific_words, InRange(1, kMaxWords),
                   R{R::kNamed, {"hybrid"}}),
            Number("alpha", &M::alpha, kPositive, R{R::kTopics}),
            Number("beta", &M::beta, kPositive, R{R::kTopics}),
            Number("gibbs_iterations", &M::gibbs_iterations, InRange(1, 100000), R{R::kTopics}),
            Number("rejuvenation_tokens", &M::rejuvenation_tokens, AtLeast(0, "must be >= 0"),
                   R{R::kTopics}),
            Number("specific_weight", &M::specific_weight,
                   {[](double w) { return w >= 0.0 && w <= 1.0; }, "must be in [0, 1]"},
                   R{R::kNamed, {"hybrid"}}),
            Choice("topic_assignment", &M::topic_assignment, kTopicAssignments,
                   R{R::kNamed, {"generic", "hybrid"}}),
            Choice("dictionary_update", &M::dictionary_update, kDictionaryUpdates,
                   R{R::kNamed, {"hybrid"}}),
            Number("recluster_features", &M::recluster_features,
                   AtLeast<std::int64_t>(1, "must be at least 1"), R{R::kNamed, {"hybrid"}}),
            Choice("distance", &M::distance, detail::kDistanceNames, R{R::kWords, {"esf"}}),
            Number("kmeans_iterations", &M::kmeans_iterations, InRange(1, 100000), R{R::kWords}),
            Number("seed", &M::seed, {}, R{R::kWords}),
            Number("threads", &M::threads, AtLeast(0, "must be >= 0 (0 = every core)"),
                   R{R::kEvery}),
            Number("specific_neighbours", &M::specific_neighbours, InRange(1, 1000),
                   R{R::kNamed, {"local-lda", "hybrid"}}),
            Choice("bow_shared_half", &M::bow_shared_half, oe3d::detail::kBoolNames,
                   R{R::kNamed, {"hybrid"}}),
            Choice("local_space", &M::local_space, kLocalSpaces, R{R::kNamed, {"local-lda"}}),
        });
    return table;
}

}  // namespace

void MethodParams::Validate() const { Table().Validate(*this); }

std::vector<std::pair<std::string, std::string>> MethodParams::Fields() const {
    return Table().Fields(*this);
}

void MethodParams::Set(std::string_view name, std::string_view value) {
    if (!Table().Set(*this, name, value)) Table().Unknown(name);
}

MethodParams MethodParams::RecordBase() {
    MethodParams params;
    params.local_space = LocalLdaSpace::kProportions;  // records before local_space existed
    return params;
}

std::vector<std::string> MethodNames() {
    std::vector<std::string> names;
    for (const auto& entry : Entries()) names.emplace_back(entry.name);
    return names;
}

bool NeedsPool(std::string_view method) { return Entry(method).needs_pool; }

bool ReadsEsf(std::string_view method) { return Entry(method).reads_esf; }

bool UsesParameter(std::string_view method, std::string_view field) {
    const MethodEntry& entry = Entry(method);
    const auto* row = Table().Find(field);
    if (row == nullptr) Table().Unknown(field);
    return Reads(entry, row->meta);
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
