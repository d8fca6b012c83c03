// The histogram methods: bow, lda, local-lda, generic and hybrid (see method.h). They share
// the stored instances, the shared dictionary (k-means of the pool) and each instance's words,
// and differ in what they learn from the words and how an object becomes a histogram.
//
// Lazy recomputation: a change of topics or of a category dictionary only marks the affected
// stored representations dirty; the next Distances call (const, possibly on many threads)
// recomputes them once under cache_mutex_, as the paper recomputes representations from the
// stored spin images.
#include <algorithm>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>

#include "methods.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/core/random.h"
#include "oe3d/dictionary/incremental_kmeans.h"
#include "oe3d/dictionary/kmeans.h"
#include "oe3d/representation/distance.h"
#include "oe3d/topics/lda.h"

namespace oe3d::representation::detail {
namespace {

constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kCacheVersion = 1;  // SaveCaches

enum class Kind { kBow, kLda, kLocalLda, kGeneric, kHybrid };

Kind KindOf(const std::string& method) {
    if (method == "bow") return Kind::kBow;
    if (method == "lda") return Kind::kLda;
    if (method == "local-lda") return Kind::kLocalLda;
    if (method == "generic") return Kind::kGeneric;
    return Kind::kHybrid;
}

// FNV-1a over the word indices: the seed of a target's fold-in inference, so that Recognize is
// const and the same target always gets the same topic proportions.
std::uint64_t HashWords(std::span<const int> words, std::uint64_t salt) {
    std::uint64_t hash = 1469598103934665603ull ^ salt;
    for (int word : words) {
        hash ^= static_cast<std::uint32_t>(word);
        hash *= 1099511628211ull;
    }
    return hash;
}

std::span<const float> Span(const Vector& v) { return {v.data(), std::size_t(v.size())}; }
std::span<const float> Span(const FeatureMatrix& m) { return {m.data(), std::size_t(m.size())}; }

// A list of vectors (Vector) or matrices (FeatureMatrix): its size, then each.
template <typename T>
void PutList(ByteWriter& out, const std::vector<T>& values) {
    out.Put<std::uint64_t>(values.size());
    for (const auto& value : values) {
        if constexpr (std::is_same_v<T, Vector>) {
            out.PutVector(value);
        } else {
            out.PutMatrix(value);
        }
    }
}

template <typename T>
std::vector<T> GetList(ByteReader& in) {
    const auto count = in.Get<std::uint64_t>();
    std::vector<T> values;
    for (std::uint64_t i = 0; i < count; ++i) {
        if constexpr (std::is_same_v<T, Vector>) {
            values.push_back(in.GetVector());
        } else {
            values.push_back(in.GetMatrix());
        }
    }
    return values;
}

class HistogramMethod final : public Method {
  public:
    HistogramMethod(const MethodParams& params, const FeatureMatrix* pool)
        : params_(params), kind_(KindOf(params.method)) {
        if (pool != nullptr) {
            dictionary::KMeansParams kmeans;
            kmeans.clusters = params_.shared_words;
            kmeans.max_iterations = params_.kmeans_iterations;
            kmeans.seed = params_.seed;
            kmeans.threads = params_.threads;
            words_ = dictionary::KMeans(*pool, kmeans).centres;
            bins_ = static_cast<int>(words_.cols());
            if (UsesSharedLda()) shared_lda_.emplace(LdaParamsFor(0));
        }
        // Without a pool the method is empty until Load: no model of the (unchecked) params yet.
    }

    std::string_view name() const override { return params_.method; }

    void AddInstances(int category, std::span<const FeatureMatrix> views) override {
        RequireSpinImages();
        if (words_.rows() == 0) throw InvalidInput("method " + params_.method + ": no dictionary");
        CheckViews(name(), category, NumCategories(), views, bins_);
        const bool is_new = category == NumCategories();
        std::vector<std::vector<int>> words(views.size());
        for (std::size_t v = 0; v < views.size(); ++v) {
            words[v] = views[v].rows() > 0
                           ? dictionary::NearestCentres(words_, views[v], params_.threads)
                           : std::vector<int>{};
        }
        if (is_new) {
            instances_.emplace_back();
            words_of_.emplace_back();
            documents_.emplace_back();
            generic_.emplace_back();
            specific_.emplace_back();
            generic_dirty_.push_back(1);
            specific_dirty_.push_back(1);
            streams_.push_back(categories_created_ + 1);
            if (kind_ == Kind::kLocalLda) local_lda_.emplace_back(LdaParamsFor(streams_.back()));
            if (kind_ == Kind::kHybrid) {
                dictionaries_.emplace_back(KMeansParamsFor(streams_.back()));
            }
            ++categories_created_;
        }
        // Dictionaries first: they read the category's earlier views.
        if (kind_ == Kind::kHybrid) {
            auto& dictionary = dictionaries_[category];
            if (dictionary.empty()) {
                std::vector<FeatureMatrix> all(instances_[category]);
                all.insert(all.end(), views.begin(), views.end());
                std::size_t rows = 0;
                for (const auto& view : all) rows += static_cast<std::size_t>(view.rows());
                if (rows > 0) dictionary.Create(all);
            } else {
                dictionary.Update(instances_[category], views);
            }
            specific_dirty_[category] = 1;
        }
        for (std::size_t v = 0; v < views.size(); ++v) {
            instances_[category].push_back(views[v]);
            topics::DocumentId id = -1;
            if (UsesSharedLda()) id = shared_lda_->AddDocument(words[v]);
            if (kind_ == Kind::kLocalLda) id = local_lda_[category].AddDocument(words[v]);
            documents_[category].push_back(id);
            words_of_[category].push_back(std::move(words[v]));
        }
        MarkChanged(category);
    }

    void RemoveCategory(int category) override {
        RequireSpinImages();
        CheckCategory(name(), category, NumCategories());
        if (UsesSharedLda()) shared_lda_->RemoveDocuments(documents_[category]);
        auto erase = [category](auto& values) { values.erase(values.begin() + category); };
        erase(instances_);
        erase(words_of_);
        erase(documents_);
        erase(streams_);
        erase(generic_);
        erase(specific_);
        erase(generic_dirty_);
        erase(specific_dirty_);
        if (kind_ == Kind::kLocalLda) erase(local_lda_);
        if (kind_ == Kind::kHybrid) erase(dictionaries_);
        const auto cached = static_cast<std::size_t>(category);
        if (local_phi_.size() > cached) erase(local_phi_);
        if (local_topic_vectors_.size() > cached) erase(local_topic_vectors_);
        if (UsesSharedLda()) all_generic_dirty_ = true;
    }

    void UpdateTopics() override {
        RequireSpinImages();
        if (UsesSharedLda()) {
            shared_lda_->Sweep(params_.gibbs_iterations);
            all_generic_dirty_ = true;
        }
        if (kind_ == Kind::kLocalLda) {
            for (std::size_t c = 0; c < local_lda_.size(); ++c) {
                local_lda_[c].Sweep(params_.gibbs_iterations);
                generic_dirty_[c] = 1;
            }
        }
    }

    int NumCategories() const override { return static_cast<int>(instances_.size()); }
    int NumInstances(int category) const override {
        CheckCategory(name(), category, NumCategories());
        return static_cast<int>(instances_[category].size());
    }
    const FeatureMatrix& InstanceFeatures(int category, int instance) const override {
        RequireSpinImages();
        CheckCategory(name(), category, NumCategories());
        if (instance < 0 || instance >= NumInstances(category)) {
            throw InvalidArgument("method " + params_.method + ": instance " +
                                  std::to_string(instance) + " out of range");
        }
        return instances_[category][instance];
    }

    std::vector<std::vector<double>> Distances(const FeatureMatrix& target) const override {
        if (target.rows() > 0 && target.cols() != bins_) {
            throw InvalidInput("method " + params_.method + ": target has " +
                               std::to_string(target.cols()) + " bins per spin image, expected " +
                               std::to_string(bins_));
        }
        if (!target.allFinite()) {
            throw InvalidInput("method " + params_.method + ": target is not finite");
        }
        Refresh();
        const int categories = NumCategories();
        const std::vector<int> words = target.rows() > 0 && words_.rows() > 0
                                           ? dictionary::NearestCentres(words_, target, 1)
                                           : std::vector<int>{};
        // The target's description shared by every category (empty for local-lda).
        Vector shared;
        if (kind_ != Kind::kLocalLda) shared = Describe(target, words);
        std::vector<std::vector<double>> result(categories);
        ParallelFor(static_cast<std::size_t>(categories), params_.threads, [&](std::size_t c) {
            const int cat = static_cast<int>(c);
            Vector own;  // the target as category c describes it
            if (kind_ == Kind::kLocalLda) {
                own = LocalTarget(cat, target, words);
            } else if (kind_ == Kind::kHybrid) {
                own = SpecificHistogram(cat, target);
            }
            auto& out = result[c];
            out.resize(instances_[c].size());
            std::vector<float> a;
            std::vector<float> b;
            for (std::size_t i = 0; i < out.size(); ++i) {
                if (kind_ == Kind::kHybrid) {
                    Concatenate(shared, own, a);
                    Concatenate(generic_[c][i], specific_[c][i], b);
                    out[i] = HistogramDistance(params_.distance, a, b);
                } else {
                    const Vector& t = kind_ == Kind::kLocalLda ? own : shared;
                    out[i] = HistogramDistance(params_.distance, Span(t), Span(generic_[c][i]));
                }
            }
        });
        return result;
    }

    void Save(ByteWriter& out) const override {
        out.Header("OEHM", kVersion);
        out.PutString(params_.method);
        out.Put<std::int32_t>(bins_);
        out.PutMatrix(words_);
        out.Put<std::int64_t>(categories_created_);
        out.Put<std::uint64_t>(instances_.size());
        for (std::size_t c = 0; c < instances_.size(); ++c) {
            out.Put<std::int64_t>(streams_[c]);
            out.PutArray<std::int64_t>(documents_[c]);
            if (kind_ == Kind::kLocalLda) local_lda_[c].Save(out);
            if (kind_ == Kind::kHybrid) dictionaries_[c].Save(out);
        }
        out.Put<std::uint8_t>(shared_lda_ ? 1 : 0);
        if (shared_lda_) shared_lda_->Save(out);
    }

    void Load(ByteReader& in, std::vector<std::vector<FeatureMatrix>> instances) override {
        std::vector<int> counts;
        for (const auto& views : instances) counts.push_back(static_cast<int>(views.size()));
        LoadState(in, counts);
        words_of_.assign(instances.size(), {});
        for (std::size_t c = 0; c < instances.size(); ++c) {
            for (const auto& view : instances[c]) {
                if (view.rows() > 0 && view.cols() != bins_) in.Fail("instance width mismatch");
                if (!view.allFinite()) in.Fail("an instance is not finite");
                words_of_[c].push_back(
                    view.rows() > 0 ? dictionary::NearestCentres(words_, view, params_.threads)
                                    : std::vector<int>{});
            }
        }
        instances_ = std::move(instances);
        spin_images_missing_ = false;
        const std::size_t categories = instances_.size();
        generic_.assign(categories, {});
        specific_.assign(categories, {});
        local_phi_.clear();
        local_topic_vectors_.clear();
        generic_dirty_.assign(categories, 1);
        specific_dirty_.assign(categories, 1);
        all_generic_dirty_ = true;
    }

    void SaveCaches(ByteWriter& out) const override {
        Refresh();
        out.Header("OEHC", kCacheVersion);
        out.Put<std::uint64_t>(words_of_.size());
        for (std::size_t c = 0; c < words_of_.size(); ++c) {
            out.Put<std::uint64_t>(words_of_[c].size());
            for (const auto& words : words_of_[c]) out.PutArray<std::int32_t>(words);
            PutList(out, generic_[c]);
            PutList(out, specific_[c]);
        }
        out.PutMatrix(topic_vectors_);
        out.PutArray<std::int32_t>(most_probable_);
        PutList(out, local_phi_);
        PutList(out, local_topic_vectors_);
    }

    bool LoadWithoutFeatures(ByteReader& state, ByteReader& caches,
                             std::span<const int> counts) override {
        LoadState(state, counts);
        LoadCaches(caches, counts);
        instances_.assign(counts.size(), {});
        for (std::size_t c = 0; c < counts.size(); ++c) instances_[c].resize(counts[c]);
        spin_images_missing_ = true;
        return true;
    }

    void AttachFeatures(std::vector<std::vector<FeatureMatrix>> instances) override {
        if (!spin_images_missing_) {
            throw std::logic_error("method " + params_.method + ": spin images attached twice");
        }
        bool same = instances.size() == instances_.size();
        for (std::size_t c = 0; same && c < instances.size(); ++c) {
            same = instances[c].size() == instances_[c].size();
            for (const auto& view : instances[c]) {
                same = same && (view.rows() == 0 || view.cols() == bins_);
            }
        }
        if (!same) {
            throw InvalidArgument("method " + params_.method +
                                  ": spin images of other instances than the restored state's");
        }
        instances_ = std::move(instances);
        spin_images_missing_ = false;
    }

    bool HasSpinImages() const override { return !spin_images_missing_; }

    int SpecificWordCount(int category) const {
        CheckCategory(name(), category, NumCategories());
        return kind_ == Kind::kHybrid ? dictionaries_[category].NumWords() : -1;
    }

  private:
    // Reads Save's state for categories of counts[c] instances. Leaves instances_, words_of_
    // and the caches to the caller.
    void LoadState(ByteReader& in, std::span<const int> counts) {
        in.ExpectHeader("OEHM", kVersion);
        if (in.GetString() != params_.method) in.Fail("saved for another method");
        bins_ = in.Get<std::int32_t>();
        words_ = in.GetMatrix();
        if (bins_ <= 0 || words_.cols() != bins_ || words_.rows() != params_.shared_words) {
            in.Fail("dictionary does not match the parameters");
        }
        if (!words_.allFinite()) in.Fail("a shared word is not finite");
        categories_created_ = in.Get<std::int64_t>();
        const auto categories = in.Get<std::uint64_t>();
        if (categories != counts.size()) {
            in.Fail("saved " + std::to_string(categories) + " categories, given " +
                    std::to_string(counts.size()));
        }
        instances_.clear();
        words_of_.clear();
        documents_.clear();
        streams_.clear();
        local_lda_.clear();
        dictionaries_.clear();
        for (std::size_t c = 0; c < categories; ++c) {
            streams_.push_back(in.Get<std::int64_t>());
            documents_.push_back(in.GetArray<std::int64_t>());
            if (documents_.back().size() != static_cast<std::size_t>(counts[c])) {
                in.Fail("category " + std::to_string(c) + ": instance count mismatch");
            }
            if (kind_ == Kind::kLocalLda) {
                local_lda_.push_back(topics::Lda::Load(in));
                CheckTopicModel(in, local_lda_.back(), documents_.back());
            }
            if (kind_ == Kind::kHybrid) {
                dictionaries_.push_back(dictionary::IncrementalKMeans::Load(in));
                const auto& dictionary = dictionaries_.back();
                if (!dictionary.empty() && dictionary.words().cols() != bins_) {
                    in.Fail("category " + std::to_string(c) + ": dictionary width mismatch");
                }
            }
        }
        shared_lda_.reset();
        if (in.Get<std::uint8_t>() != 0) shared_lda_.emplace(topics::Lda::Load(in));
        if (UsesSharedLda() != shared_lda_.has_value()) in.Fail("topic model missing");
        if (shared_lda_) {
            for (const auto& documents : documents_) CheckTopicModel(in, *shared_lda_, documents);
        }
    }

    // A loaded topic model must have the params' words, topics and iterations (a target's
    // inference runs them) and hold `documents`.
    void CheckTopicModel(const ByteReader& in, const topics::Lda& lda,
                         std::span<const topics::DocumentId> documents) const {
        const topics::LdaParams& saved = lda.params();
        if (saved.words != params_.shared_words || saved.topics != params_.topics ||
            saved.gibbs_iterations != params_.gibbs_iterations) {
            in.Fail("topic model does not match the parameters");
        }
        for (const auto id : documents) {
            if (!lda.Contains(id)) in.Fail("an instance's document is not in its topic model");
        }
    }

    // Reads what SaveCaches wrote (for categories of counts[c] instances): every cache clean.
    void LoadCaches(ByteReader& in, std::span<const int> counts) {
        in.ExpectHeader("OEHC", kCacheVersion);
        if (in.Get<std::uint64_t>() != counts.size()) in.Fail("caches of other categories");
        const std::size_t categories = counts.size();
        words_of_.assign(categories, {});
        generic_.assign(categories, {});
        specific_.assign(categories, {});
        for (std::size_t c = 0; c < categories; ++c) {
            const auto count = static_cast<std::size_t>(counts[c]);
            if (in.Get<std::uint64_t>() != count) in.Fail("caches of other instances");
            for (std::size_t i = 0; i < count; ++i) {
                words_of_[c].push_back(in.GetArray<std::int32_t>());
                for (const int word : words_of_[c].back()) {
                    if (word < 0 || word >= params_.shared_words) in.Fail("word out of range");
                }
            }
            generic_[c] = GetList<Vector>(in);
            specific_[c] = GetList<Vector>(in);
            if (generic_[c].size() != count ||
                (kind_ == Kind::kHybrid && specific_[c].size() != count)) {
                in.Fail("caches of other instances");
            }
            for (const auto& vector : generic_[c]) {
                if (vector.size() != GenericSize() || !BinsInUnitRange(Span(vector))) {
                    in.Fail("a stored representation does not match the parameters");
                }
            }
            const Eigen::Index specific =
                kind_ == Kind::kHybrid ? SpecificSize(static_cast<int>(c)) : 0;
            for (const auto& vector : specific_[c]) {
                if (vector.size() != specific || !BinsInUnitRange(Span(vector))) {
                    in.Fail("a stored specific representation does not match its dictionary");
                }
            }
        }
        topic_vectors_ = in.GetMatrix();
        most_probable_ = in.GetArray<std::int32_t>();
        local_phi_ = GetList<FeatureMatrix>(in);
        local_topic_vectors_ = GetList<FeatureMatrix>(in);
        const bool topic_vectors =
            kind_ == Kind::kGeneric || (kind_ == Kind::kHybrid && UsesSharedLda());
        if (topic_vectors &&
            (topic_vectors_.rows() != params_.topics || topic_vectors_.cols() != bins_ ||
             !topic_vectors_.allFinite() ||
             most_probable_.size() != static_cast<std::size_t>(params_.shared_words))) {
            in.Fail("topic vectors do not match the parameters");
        }
        for (const int topic : most_probable_) {
            if (topic < 0 || topic >= params_.topics) in.Fail("topic out of range");
        }
        if (kind_ == Kind::kLocalLda) {
            if (local_phi_.size() != categories || local_topic_vectors_.size() != categories) {
                in.Fail("caches of other categories");
            }
            const bool vectors = params_.local_space == LocalLdaSpace::kTopicVectors;
            for (std::size_t c = 0; c < categories; ++c) {
                const FeatureMatrix& phi = local_phi_[c];
                const FeatureMatrix& z = local_topic_vectors_[c];
                if (phi.rows() != params_.topics || phi.cols() != params_.shared_words ||
                    !BinsInUnitRange(Span(phi)) ||
                    (vectors && (z.rows() != params_.topics || z.cols() != bins_)) ||
                    !z.allFinite()) {
                    in.Fail("category " + std::to_string(c) +
                            ": topics do not match the parameters");
                }
            }
        }
        generic_dirty_.assign(categories, 0);
        specific_dirty_.assign(categories, 0);
        all_generic_dirty_ = false;
    }

    // The length of every stored representation (generic_), and of category c's specific half
    // (hybrid's specific_), as Describe, LocalInstance and SpecificHistogram make them.
    Eigen::Index GenericSize() const {
        const bool words =
            kind_ == Kind::kBow || (kind_ == Kind::kHybrid && params_.bow_shared_half) ||
            (kind_ == Kind::kLocalLda && params_.local_space == LocalLdaSpace::kWords);
        return words ? params_.shared_words : params_.topics;
    }
    Eigen::Index SpecificSize(int c) const { return std::max(1, dictionaries_[c].NumWords()); }

    // Every change and InstanceFeatures need the spin images LoadWithoutFeatures left out.
    void RequireSpinImages() const {
        if (spin_images_missing_) {
            throw std::logic_error("method " + params_.method +
                                   ": restored without its instances' spin images");
        }
    }

    bool UsesSharedLda() const {
        return kind_ == Kind::kLda || kind_ == Kind::kGeneric ||
               (kind_ == Kind::kHybrid && !params_.bow_shared_half);
    }

    topics::LdaParams LdaParamsFor(std::int64_t stream) const {
        topics::LdaParams lda;
        lda.words = params_.shared_words;
        lda.topics = params_.topics;
        lda.alpha = params_.alpha;
        lda.beta = params_.beta;
        lda.gibbs_iterations = params_.gibbs_iterations;
        lda.rejuvenation_tokens = params_.rejuvenation_tokens;
        lda.seed = Rng(params_.seed).Fork(static_cast<std::uint64_t>(stream)).Next();
        return lda;
    }

    dictionary::IncrementalKMeansParams KMeansParamsFor(std::int64_t stream) const {
        dictionary::IncrementalKMeansParams kmeans;
        kmeans.max_words = params_.specific_words;
        kmeans.rule = params_.dictionary_update == DictionaryUpdate::kRecluster
                          ? dictionary::UpdateRule::kRecluster
                          : dictionary::UpdateRule::kSequential;
        kmeans.max_iterations = params_.kmeans_iterations;
        kmeans.seed = Rng(params_.seed ^ 0x9e3779b97f4a7c15ull)
                          .Fork(static_cast<std::uint64_t>(stream))
                          .Next();
        kmeans.threads = params_.threads;
        return kmeans;
    }

    void MarkChanged(int category) {
        if (UsesSharedLda()) all_generic_dirty_ = true;
        generic_dirty_[category] = 1;
    }

    // The description every category shares: bow words, lda proportions, generic topics.
    // `words` are the nearest shared words of `features`' rows.
    Vector Describe(const FeatureMatrix& features, const std::vector<int>& words) const {
        switch (kind_) {
            case Kind::kBow:
                return dictionary::NormalisedHistogram(words, params_.shared_words);
            case Kind::kLda: {
                Rng rng(HashWords(words, params_.seed));
                return shared_lda_->Infer(words, rng);
            }
            case Kind::kHybrid:
                if (params_.bow_shared_half) {
                    return dictionary::NormalisedHistogram(words, params_.shared_words);
                }
                return GenericHistogram(features, words);
            case Kind::kGeneric:
                return GenericHistogram(features, words);
            case Kind::kLocalLda:
                break;
        }
        return {};
    }

    // local-lda: the target as category c's own topic model describes it, in params.local_space.
    Vector LocalTarget(int c, const FeatureMatrix& features, const std::vector<int>& words) const {
        if (params_.local_space == LocalLdaSpace::kTopicVectors) {
            return LocalTopicHistogram(c, features);
        }
        Rng rng(HashWords(words, params_.seed + static_cast<std::uint64_t>(streams_[c])));
        const Vector theta = local_lda_[c].Infer(words, rng);
        if (params_.local_space == LocalLdaSpace::kProportions) return theta;
        return local_phi_[c].transpose() * theta;
    }

    // local-lda: stored instance i of category c, described as LocalTarget describes a target.
    Vector LocalInstance(int c, int i) const {
        if (params_.local_space == LocalLdaSpace::kTopicVectors) {
            return LocalTopicHistogram(c, instances_[c][i]);
        }
        const Vector theta = local_lda_[c].Theta(documents_[c][i]);
        if (params_.local_space == LocalLdaSpace::kProportions) return theta;
        return local_phi_[c].transpose() * theta;
    }

    // local-lda, topic-vectors: histogram of `features` over category c's topic vectors; with
    // specific_neighbours m > 1 each spin image votes 1 / m for its m nearest, as in hybrid.
    Vector LocalTopicHistogram(int c, const FeatureMatrix& features) const {
        if (params_.specific_neighbours <= 1 || features.rows() == 0) {
            return TopicVectorHistogram(local_topic_vectors_[c], features);
        }
        return SoftHistogram(local_topic_vectors_[c], features, params_.specific_neighbours);
    }

    // Each spin image goes to its nearest topic vector. Dim: vectors (K, d), features (n, d) ->
    // (K), zero when there are no features.
    static Vector TopicVectorHistogram(const FeatureMatrix& vectors,
                                       const FeatureMatrix& features) {
        const int topics = static_cast<int>(vectors.rows());
        if (features.rows() == 0) return Vector::Zero(topics);
        return dictionary::NormalisedHistogram(dictionary::NearestCentres(vectors, features, 1),
                                               topics);
    }

    Vector GenericHistogram(const FeatureMatrix& features, const std::vector<int>& words) const {
        if (features.rows() > 0 &&
            params_.topic_assignment == TopicAssignment::kMostProbableTopic) {
            std::vector<int> topic(words.size());
            for (std::size_t t = 0; t < words.size(); ++t) topic[t] = most_probable_[words[t]];
            return dictionary::NormalisedHistogram(topic, params_.topics);
        }
        return TopicVectorHistogram(topic_vectors_, features);
    }

    Vector SpecificHistogram(int category, const FeatureMatrix& features) const {
        const auto& dictionary = dictionaries_[category];
        if (dictionary.empty() || features.rows() == 0) {
            return Vector::Zero(std::max(1, dictionary.NumWords()));
        }
        if (params_.specific_neighbours <= 1) {
            return dictionary::WordHistogram(dictionary.words(), features);
        }
        return SoftHistogram(dictionary.words(), features, params_.specific_neighbours);
    }

    // Each row of `features` votes 1 / m for each of its m nearest words (ties: lower index);
    // normalised to sum to 1. Dim: words (k, d), features (n, d) -> (k).
    static Vector SoftHistogram(const FeatureMatrix& words, const FeatureMatrix& features,
                                int neighbours) {
        const int k = static_cast<int>(words.rows());
        const int m = std::min(neighbours, k);
        const Vector word_norms = words.rowwise().squaredNorm();
        // Dim: (n, k); |x - c|^2 up to the row's constant |x|^2.
        const Eigen::MatrixXf cross = features * words.transpose();
        Vector histogram = Vector::Zero(k);
        std::vector<std::pair<float, int>> row(static_cast<std::size_t>(k));
        for (Eigen::Index r = 0; r < features.rows(); ++r) {
            for (int j = 0; j < k; ++j) row[j] = {word_norms[j] - 2.0f * cross(r, j), j};
            std::partial_sort(row.begin(), row.begin() + m, row.end());
            for (int j = 0; j < m; ++j) histogram[row[j].second] += 1.0f;
        }
        return histogram / histogram.sum();
    }

    // The hybrid representation: [(1 - w) generic, w specific], w = specific_weight. With
    // chi-squared (homogeneous of degree 1 and a sum over bins) its distance is
    // (1 - w) chi2(generic halves) + w chi2(specific halves).
    void Concatenate(const Vector& generic, const Vector& specific, std::vector<float>& out) const {
        const auto w = static_cast<float>(params_.specific_weight);
        const std::size_t g = static_cast<std::size_t>(generic.size());
        out.resize(g + static_cast<std::size_t>(specific.size()));
        for (std::size_t j = 0; j < g; ++j) out[j] = (1.0f - w) * generic[j];
        for (std::size_t j = 0; j < static_cast<std::size_t>(specific.size()); ++j) {
            out[g + j] = w * specific[j];
        }
    }

    // Recomputes every dirty stored representation (thread-safe for concurrent const callers).
    void Refresh() const {
        std::lock_guard guard(cache_mutex_);
        const int categories = NumCategories();
        if (all_generic_dirty_) {
            if (kind_ == Kind::kGeneric || (kind_ == Kind::kHybrid && UsesSharedLda())) {
                const FeatureMatrix phi = shared_lda_->Phi();
                topic_vectors_ = topics::TopicVectors(phi, words_);
                most_probable_ = shared_lda_->MostProbableTopic();
            }
            std::fill(generic_dirty_.begin(), generic_dirty_.end(), 1);
            all_generic_dirty_ = false;
        }
        if (kind_ == Kind::kLocalLda) {
            local_phi_.resize(static_cast<std::size_t>(categories));
            local_topic_vectors_.resize(static_cast<std::size_t>(categories));
            for (int c = 0; c < categories; ++c) {
                if (!generic_dirty_[c]) continue;
                local_phi_[c] = local_lda_[c].Phi();
                if (params_.local_space == LocalLdaSpace::kTopicVectors) {
                    local_topic_vectors_[c] = topics::TopicVectors(local_phi_[c], words_);
                }
            }
        }
        std::vector<std::pair<int, int>> work;  // (category, instance)
        for (int c = 0; c < categories; ++c) {
            if (!generic_dirty_[c] && !(kind_ == Kind::kHybrid && specific_dirty_[c])) continue;
            if (generic_dirty_[c]) generic_[c].resize(instances_[c].size());
            if (kind_ == Kind::kHybrid && specific_dirty_[c]) {
                specific_[c].resize(instances_[c].size());
            }
            for (int i = 0; i < static_cast<int>(instances_[c].size()); ++i) {
                work.emplace_back(c, i);
            }
        }
        ParallelFor(work.size(), params_.threads, [&](std::size_t w) {
            const auto [c, i] = work[w];
            const FeatureMatrix& features = instances_[c][i];
            if (generic_dirty_[c]) {
                if (kind_ == Kind::kLda) {
                    generic_[c][i] = shared_lda_->Theta(documents_[c][i]);
                } else if (kind_ == Kind::kLocalLda) {
                    generic_[c][i] = LocalInstance(c, i);
                } else {
                    generic_[c][i] = Describe(features, words_of_[c][i]);
                }
            }
            if (kind_ == Kind::kHybrid && specific_dirty_[c]) {
                specific_[c][i] = SpecificHistogram(c, features);
            }
        });
        std::fill(generic_dirty_.begin(), generic_dirty_.end(), 0);
        std::fill(specific_dirty_.begin(), specific_dirty_.end(), 0);
    }

    MethodParams params_;
    Kind kind_;
    int bins_ = 0;
    // Dim: (V, bins); the shared dictionary (k-means of the pool).
    FeatureMatrix words_;
    std::int64_t categories_created_ = 0;  // seeds each new category's models

    // instances_[c][i] Dim: (keypoints, bins); words_of_[c][i] Dim: (keypoints).
    std::vector<std::vector<FeatureMatrix>> instances_;
    bool spin_images_missing_ = false;  // LoadWithoutFeatures: instances_ holds empty matrices
    std::vector<std::vector<std::vector<int>>> words_of_;
    std::vector<std::vector<topics::DocumentId>> documents_;  // -1 for methods without LDA
    std::vector<std::int64_t> streams_;  // per category: its creation number, seeds its models

    std::optional<topics::Lda> shared_lda_;                    // lda, generic, hybrid
    std::vector<topics::Lda> local_lda_;                       // local-lda, per category
    std::vector<dictionary::IncrementalKMeans> dictionaries_;  // hybrid, per category

    // Lazily recomputed (under cache_mutex_). SaveCaches and LoadCaches persist every cache
    // below: a new cache must be added to both.
    mutable std::mutex cache_mutex_;
    mutable bool all_generic_dirty_ = true;
    mutable std::vector<char> generic_dirty_;       // per category
    mutable std::vector<char> specific_dirty_;      // per category (hybrid)
    mutable FeatureMatrix topic_vectors_;           // Dim: (K, bins)
    mutable std::vector<int> most_probable_;        // Dim: (V)
    mutable std::vector<FeatureMatrix> local_phi_;  // local-lda, per category. Dim: (K, V)
    mutable std::vector<FeatureMatrix> local_topic_vectors_;  // local-lda. Dim: (K, bins)
    mutable std::vector<std::vector<Vector>> generic_;        // the shared half / the whole rep
    mutable std::vector<std::vector<Vector>> specific_;       // hybrid: the category-specific half
};

}  // namespace

int SpecificWords(const Method& method, int category) {
    const auto* histogram = dynamic_cast<const HistogramMethod*>(&method);
    return histogram == nullptr ? -1 : histogram->SpecificWordCount(category);
}

std::unique_ptr<Method> CreateHistogramMethod(const MethodParams& params,
                                              const FeatureMatrix* pool) {
    return std::make_unique<HistogramMethod>(params, pool);
}

}  // namespace oe3d::representation::detail
