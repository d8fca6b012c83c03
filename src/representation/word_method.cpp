#include "word_method.h"

#include <cstring>
#include <string>

#include "methods.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/core/random.h"
#include "oe3d/dictionary/kmeans.h"
#include "oe3d/representation/distance.h"
#include "word_histograms.h"

namespace oe3d::representation::detail {
namespace {

// SaveState, tag OEHM. Version 2: padding before each category model, so that a hybrid's
// category dictionaries are viewed where they lie (IncrementalKMeans::Load); version 1 is read
// by copying them.
constexpr std::uint32_t kVersion = 2;
// SaveDerived, tag OEHC. Version 2: padding before each block of stored representations
// (PutRows), so that they are viewed where they lie; version 1 is read by copying them.
constexpr std::uint32_t kCacheVersion = 2;

}  // namespace

WordMethod::WordMethod(const MethodParams& params, const FeatureMatrix* pool, bool shared_topics)
    : Method(params), shared_topics_(shared_topics) {
    if (pool != nullptr) {
        dictionary::KMeansParams kmeans;
        kmeans.clusters = params.shared_words;
        kmeans.max_iterations = params.kmeans_iterations;
        kmeans.seed = params.seed;
        kmeans.threads = params.threads;
        words_ = dictionary::KMeans(*pool, kmeans).centres;
        bins_ = static_cast<int>(words_.cols());
        if (shared_topics_) shared_lda_.emplace(LdaParamsFor(0));
    }
    // Without a pool the method is empty until Load: no model of the (unchecked) params yet.
}

std::span<const features::ViewFeatures> WordMethod::Earlier(int category) const {
    if (category >= NumCategories()) return {};
    return instances()[category];
}

topics::LdaParams WordMethod::LdaParamsFor(std::int64_t stream) const {
    topics::LdaParams lda;
    lda.words = params().shared_words;
    lda.topics = params().topics;
    lda.alpha = params().alpha;
    lda.beta = params().beta;
    lda.gibbs_iterations = params().gibbs_iterations;
    lda.rejuvenation_tokens = params().rejuvenation_tokens;
    lda.seed = Rng(params().seed).Fork(static_cast<std::uint64_t>(stream)).Next();
    return lda;
}

topics::DocumentId WordMethod::AddDocument(int /*category*/, std::span<const int> words) {
    return shared_lda_ ? shared_lda_->AddDocument(words) : -1;
}

void WordMethod::CompareCategory(int category, const Vector& shared,
                                 const features::ViewFeatures& /*target*/,
                                 const std::vector<int>& /*words*/,
                                 std::vector<double>& out) const {
    thread_local std::vector<std::span<const float>> rows;
    rows.resize(out.size());
    for (std::size_t i = 0; i < out.size(); ++i) rows[i] = stored_.whole[category].Row(i);
    HistogramDistances(params().distance, Span(shared), rows, out);
}

void WordMethod::Learn(int category, std::span<const features::ViewFeatures> views) {
    if (words_.rows() == 0) throw InvalidInput("method " + params().method + ": no dictionary");
    CheckSpinImages(name(), views, bins_);
    EnsureTopicModel();
    std::vector<std::vector<int>> words(views.size());
    for (std::size_t v = 0; v < views.size(); ++v) {
        words[v] = WordsOf(words_, views[v].spin_images, Threads());
    }
    if (category == NumCategories()) {
        words_of_.emplace_back();
        words_raw_.push_back(0);
        raw_words_.emplace_back();
        documents_.emplace_back();
        stored_.AddCategory();
        streams_.push_back(categories_created_ + 1);
        NewCategoryModel(streams_.back());
        ++categories_created_;
    }
    DecodeWords(category);
    // Category models first: they read the category's earlier views.
    LearnCategoryModel(category, views);
    for (std::size_t v = 0; v < views.size(); ++v) {
        documents_[category].push_back(AddDocument(category, words[v]));
        words_of_[category].push_back(std::move(words[v]));
    }
    if (shared_topics_) stored_.all_dirty = true;
    stored_.whole_dirty[category] = 1;
}

void WordMethod::Unlearn(int category) {
    EnsureTopicModel();
    if (shared_lda_) shared_lda_->RemoveDocuments(documents_[category]);
    words_of_.erase(words_of_.begin() + category);
    words_raw_.erase(words_raw_.begin() + category);
    raw_words_.erase(raw_words_.begin() + category);
    documents_.erase(documents_.begin() + category);
    streams_.erase(streams_.begin() + category);
    stored_.EraseCategory(category);
    EraseCategoryModel(category);
    if (shared_topics_) stored_.all_dirty = true;
}

void WordMethod::Relearn() {
    EnsureTopicModel();
    if (shared_lda_) {
        shared_lda_->Sweep(params().gibbs_iterations);
        stored_.all_dirty = true;
    }
    SweepCategoryModels();
}

std::vector<std::vector<double>> WordMethod::Compare(const features::ViewFeatures& target) const {
    CheckTarget(name(), target, bins_);
    Refresh();
    const FeatureMatrix& spins = target.spin_images;
    const std::vector<int> words = spins.rows() > 0 && words_.rows() > 0
                                       ? dictionary::NearestCentres(words_, spins, 1)
                                       : std::vector<int>{};
    const Vector shared = DescribeShared(target, words);
    const int categories = NumCategories();
    std::vector<std::vector<double>> result(categories);
    ParallelFor(static_cast<std::size_t>(categories), Threads(), [&](std::size_t c) {
        result[c].resize(instances()[c].size());
        CompareCategory(static_cast<int>(c), shared, target, words, result[c]);
    });
    return result;
}

void WordMethod::SaveState(ByteWriter& out) const {
    out.Header("OEHM", kVersion);
    out.PutString(params().method);
    out.Put<std::int32_t>(bins_);
    out.PutMatrix(words_);
    out.Put<std::int64_t>(categories_created_);
    out.Put<std::uint64_t>(streams_.size());
    for (std::size_t c = 0; c < streams_.size(); ++c) {
        out.Put<std::int64_t>(streams_[c]);
        out.PutArray<std::int64_t>(documents_[c]);
        out.PadTo(alignof(float));
        SaveCategoryModel(out, static_cast<int>(c));
    }
    if (lda_raw_) {
        out.Put<std::uint8_t>(1);
        out.PutShared(raw_lda_);  // unchanged since it was read
    } else {
        out.Put<std::uint8_t>(shared_lda_ ? 1 : 0);
        if (shared_lda_) shared_lda_->Save(out);
    }
}

void WordMethod::ReadState(ByteReader& in, std::span<const int> counts, bool lazy_topics) {
    const std::uint32_t version = in.ExpectHeader("OEHM", kVersion);
    if (in.GetString() != params().method) in.Fail("saved for another method");
    bins_ = in.Get<std::int32_t>();
    words_ = in.GetMatrix();
    if (bins_ <= 0 || words_.cols() != bins_ || words_.rows() != params().shared_words) {
        in.Fail("dictionary does not match the parameters");
    }
    if (!words_.allFinite()) in.Fail("a shared word is not finite");
    categories_created_ = in.Get<std::int64_t>();
    const auto categories = in.Get<std::uint64_t>();
    if (categories != counts.size()) {
        in.Fail("saved " + std::to_string(categories) + " categories, given " +
                std::to_string(counts.size()));
    }
    words_of_.clear();
    words_raw_.clear();
    raw_words_.clear();
    documents_.clear();
    streams_.clear();
    ClearModels();
    for (std::size_t c = 0; c < categories; ++c) {
        streams_.push_back(in.Get<std::int64_t>());
        documents_.push_back(in.GetArray<std::int64_t>());
        if (documents_.back().size() != static_cast<std::size_t>(counts[c])) {
            in.Fail("category " + std::to_string(c) + ": instance count mismatch");
        }
        if (version >= 2) in.SkipPadding(alignof(float));
        LoadCategoryModel(in, static_cast<int>(c));
    }
    shared_lda_.reset();
    lda_raw_ = false;
    raw_lda_ = SharedBytes();
    const bool has_lda = in.Get<std::uint8_t>() != 0;
    if (shared_topics_ != has_lda) in.Fail("topic model missing");
    if (has_lda && lazy_topics && RecognizesWithoutTopicModel()) {
        // The LDA is the last part of the state (SaveState, the end of Agent::Save): kept
        // encoded, decoded and checked by the first change (EnsureTopicModel).
        const std::size_t start = in.offset();
        (void)in.Take(in.size() - start);
        raw_lda_ = in.KeepSince(start);
        lda_raw_ = true;
        lda_what_ = in.what();
        return;
    }
    if (has_lda) shared_lda_.emplace(topics::Lda::Load(in));
    if (shared_lda_) {
        for (const auto& documents : documents_) {
            CheckTopicModel(in, *shared_lda_, params(), documents);
        }
    }
}

void WordMethod::LoadState(ByteReader& in) {
    const auto& views = instances();
    std::vector<int> counts;
    for (const auto& category : views) counts.push_back(static_cast<int>(category.size()));
    ReadState(in, counts, /*lazy_topics=*/false);
    words_of_.assign(views.size(), {});
    words_raw_.assign(views.size(), 0);
    raw_words_.assign(views.size(), {});
    for (std::size_t c = 0; c < views.size(); ++c) {
        for (const auto& view : views[c]) {
            const FeatureMatrix& spins = view.spin_images;
            if (spins.rows() > 0 && spins.cols() != bins_) in.Fail("instance width mismatch");
            if (!spins.allFinite()) in.Fail("an instance is not finite");
            words_of_[c].push_back(WordsOf(words_, spins, Threads()));
        }
    }
    stored_.Reset(views.size());
    ResetModels();
}

void WordMethod::SaveDerived(ByteWriter& out) const {
    Refresh();
    out.Header("OEHC", kCacheVersion);
    out.Put<std::uint64_t>(words_of_.size());
    for (std::size_t c = 0; c < words_of_.size(); ++c) {
        if (words_raw_[c] != 0) {
            out.Put<std::uint64_t>(instances()[c].size());
            out.PutShared(raw_words_[c]);
        } else {
            out.Put<std::uint64_t>(words_of_[c].size());
            for (const auto& words : words_of_[c]) out.PutArray<std::int32_t>(words);
        }
        PutRows(out, stored_.whole[c]);
        PutRows(out, stored_.specific[c]);
    }
    ModelCaches models;
    SaveModels(models);
    PutModelCaches(out, models);
}

void WordMethod::ReadCaches(ByteReader& in, std::span<const int> counts) {
    const std::uint32_t version = in.ExpectHeader("OEHC", kCacheVersion);
    if (in.Get<std::uint64_t>() != counts.size()) in.Fail("caches of other categories");
    const std::size_t categories = counts.size();
    words_of_.assign(categories, {});
    words_raw_.assign(categories, 1);
    raw_words_.assign(categories, {});
    stored_.Reset(categories);
    const auto whole_size = static_cast<std::size_t>(RepresentationSize());
    // Reads the `count` rows of `size` floats that PutRows wrote into block: a view of the
    // caches where they are aligned and kept alive (RowBlock::ViewOrCopy), else a copy.
    const auto read_rows = [&](RowBlock& block, std::size_t count, std::size_t size,
                               const char* mismatch) {
        if (version >= 2) in.SkipPadding(alignof(float));
        if (in.Get<std::uint64_t>() != count) in.Fail("caches of other instances");
        const std::uint8_t* first = nullptr;
        for (std::size_t i = 0; i < count; ++i) {
            if (in.Get<std::uint64_t>() != size) in.Fail(mismatch);
            const auto row = in.Take(size * sizeof(float));
            if (i == 0) first = row.data();
        }
        block.ViewOrCopy(first, count, size, sizeof(std::uint64_t) + size * sizeof(float),
                         in.owner());
        for (std::size_t i = 0; i < count; ++i) {
            if (!BinsInUnitRange(block.Row(i))) in.Fail(mismatch);
        }
    };
    for (std::size_t c = 0; c < categories; ++c) {
        const auto count = static_cast<std::size_t>(counts[c]);
        if (in.Get<std::uint64_t>() != count) in.Fail("caches of other instances");
        // Checked here as GetArray and the range check would, kept encoded (DecodeWords).
        const std::size_t start = in.offset();
        const std::int32_t shared_words = params().shared_words;
        for (std::size_t i = 0; i < count; ++i) {
            const auto n = in.Get<std::uint64_t>();
            if (n > (in.size() - in.offset()) / sizeof(std::int32_t)) {
                in.Fail("array length past the end");
            }
            const auto bytes = in.Take(static_cast<std::size_t>(n) * sizeof(std::int32_t));
            int bad = 0;
            for (std::size_t j = 0; j < bytes.size(); j += sizeof(std::int32_t)) {
                std::int32_t word;
                std::memcpy(&word, bytes.data() + j, sizeof(word));
                bad |= static_cast<int>(word < 0) | static_cast<int>(word >= shared_words);
            }
            if (bad != 0) in.Fail("word out of range");
        }
        raw_words_[c] = in.KeepSince(start);
        read_rows(stored_.whole[c], count, whole_size,
                  "a stored representation does not match the parameters");
        if (HasSpecificHalf()) {
            read_rows(stored_.specific[c], count, static_cast<std::size_t>(SpecificSize(int(c))),
                      "a stored specific representation does not match its dictionary");
        } else {
            read_rows(stored_.specific[c], 0, 0, "caches of other instances");
        }
    }
    ModelCaches models = GetModelCaches(in);
    for (const int topic : models.most_probable) {
        if (topic < 0 || topic >= params().topics) in.Fail("topic out of range");
    }
    LoadModels(in, std::move(models), categories);
    stored_.MarkClean();
}

bool WordMethod::LoadDerived(ByteReader& state, const CachesSource& caches,
                             std::span<const int> counts) {
    ReadState(state, counts, /*lazy_topics=*/true);
    ReadCaches(caches(), counts);
    return true;
}

bool WordMethod::Fits(const features::ViewFeatures& view) const {
    return view.spin_images.rows() == 0 || view.spin_images.cols() == bins_;
}

std::vector<int> WordMethod::ReadsToLearn(int category) const {
    std::vector<int> needed;
    if (shared_topics_ && WholeReadsSpinImages()) {
        // The topics move with every change: every stored representation is recomputed.
        for (int c = 0; c < NumCategories(); ++c) needed.push_back(c);
    } else if ((WholeReadsSpinImages() || SpecificReadsSpinImages()) &&
               category < NumCategories()) {
        needed.push_back(category);
    }
    return needed;
}

void WordMethod::StoredDistancesFrom(int category, int i, std::span<const int> others,
                                     std::span<double> out) const {
    thread_local std::vector<std::span<const float>> rows;
    rows.resize(others.size());
    for (std::size_t k = 0; k < others.size(); ++k) {
        rows[k] = stored_.whole[category].Row(static_cast<std::size_t>(others[k]));
    }
    HistogramDistances(params().distance, stored_.whole[category].Row(i), rows, out);
}

void WordMethod::StoredPairDistances(int category, std::span<const std::pair<int, int>> pairs,
                                     std::span<double> out) const {
    Refresh();
    // Each run of pairs from the same instance at once (the distance scales ask for an
    // instance's distances to the others of its category).
    std::vector<int> others;
    for (std::size_t p = 0; p < pairs.size();) {
        std::size_t end = p;
        others.clear();
        while (end < pairs.size() && pairs[end].first == pairs[p].first) {
            others.push_back(pairs[end++].second);
        }
        StoredDistancesFrom(category, pairs[p].first, others, out.subspan(p, end - p));
        p = end;
    }
}

void WordMethod::EnsureTopicModel() const {
    if (!lda_raw_) return;
    ByteReader in(raw_lda_.span(), lda_what_);
    topics::Lda lda = topics::Lda::Load(in);
    in.ExpectEnd();
    for (const auto& documents : documents_) CheckTopicModel(in, lda, params(), documents);
    shared_lda_.emplace(std::move(lda));
    lda_raw_ = false;
    raw_lda_ = SharedBytes();
}

void WordMethod::DecodeWords(int category) const {
    if (words_raw_[category] == 0) return;
    ByteReader in(raw_words_[category].span(), "method " + params().method + ": cached words");
    auto& words = words_of_[category];
    words.clear();
    words.reserve(instances()[category].size());
    for (std::size_t i = 0; i < instances()[category].size(); ++i) {
        words.push_back(in.GetArray<std::int32_t>());
    }
    in.ExpectEnd();
    words_raw_[category] = 0;
    raw_words_[category] = SharedBytes();
}

void WordMethod::Refresh() const {
    std::lock_guard guard(cache_mutex_);
    const int categories = NumCategories();
    if (stored_.all_dirty) {
        EnsureTopicModel();
        RefreshSharedModels();
        std::fill(stored_.whole_dirty.begin(), stored_.whole_dirty.end(), 1);
        stored_.all_dirty = false;
    }
    RefreshCategoryModels();
    const bool specific = HasSpecificHalf();
    std::vector<std::pair<int, int>> work;  // (category, instance)
    for (int c = 0; c < categories; ++c) {
        const bool whole_dirty = stored_.whole_dirty[c] != 0;
        const bool specific_dirty = specific && stored_.specific_dirty[c] != 0;
        if (!whole_dirty && !specific_dirty) continue;
        // FeaturesNeededToAdd attached what a change needs; anything else is a bug, and
        // recomputing from the placeholders would give wrong representations.
        if (((whole_dirty && WholeReadsSpinImages()) ||
             (specific_dirty && SpecificReadsSpinImages())) &&
            !HasFeatures(c)) {
            throw FeaturesNotAttached("method " + params().method + ": category " +
                                      std::to_string(c) +
                                      " must be recomputed from features it was restored without");
        }
        const std::size_t count = instances()[c].size();
        if (whole_dirty) DecodeWords(c);
        if (whole_dirty) {
            stored_.whole[c].Reset(count, static_cast<std::size_t>(RepresentationSize()));
        }
        if (specific_dirty) stored_.specific[c].Reset(count, std::size_t(SpecificSize(c)));
        for (int i = 0; i < static_cast<int>(count); ++i) work.emplace_back(c, i);
    }
    ParallelFor(work.size(), Threads(), [&](std::size_t w) {
        const auto [c, i] = work[w];
        if (stored_.whole_dirty[c]) stored_.whole[c].SetRow(i, Represent(c, i));
        if (specific && stored_.specific_dirty[c]) {
            stored_.specific[c].SetRow(i, RepresentSpecific(c, i));
        }
    });
    stored_.MarkClean();
}

}  // namespace oe3d::representation::detail
