#include "oe3d/topics/lda.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "gibbs_kernel.h"
#include "oe3d/core/error.h"

namespace oe3d::topics {
namespace {

constexpr char kTag[] = "OELD";
constexpr std::uint32_t kVersion = 1;
constexpr int kMaxTopics = 10000;
constexpr int kMaxWords = 1000000;
// Load refuses a model whose n[w][k] table would hold more counts than 2^26 (256 MiB, e.g.
// V 65,000 x K 1,000) or whose n[d][k] table more than 2^28 (1 GiB, e.g. 260,000 views x K
// 1,000, a whole Washington RGB-D set): a corrupted header must not make it allocate more.
constexpr std::uint64_t kMaxLoadedWordCounts = std::uint64_t{1} << 26;
constexpr std::uint64_t kMaxLoadedDocumentCounts = std::uint64_t{1} << 28;

[[noreturn]] void Bad(const std::string& field, const std::string& problem) {
    throw InvalidArgument("LDA parameter " + field + ": " + problem);
}

int Padded(int topics) {
    return (topics + internal::kLanes - 1) / internal::kLanes * internal::kLanes;
}

float Inverse(std::int32_t count, float v_beta) {
    return 1.0f / (static_cast<float>(count) + v_beta);
}

void CheckWords(std::span<const int> words, int vocabulary) {
    for (const int w : words) {
        if (w < 0 || w >= vocabulary) {
            throw InvalidArgument("LDA document: word " + std::to_string(w) + " outside 0.." +
                                  std::to_string(vocabulary - 1));
        }
    }
}

}  // namespace

void LdaParams::Validate() const {
    if (words < 1 || words > kMaxWords) Bad("words", "must be in 1..1000000");
    if (topics < 1 || topics > kMaxTopics) Bad("topics", "must be in 1..10000");
    if (!(alpha > 0.0) || !std::isfinite(alpha)) Bad("alpha", "must be a finite number > 0");
    if (!(beta > 0.0) || !std::isfinite(beta)) Bad("beta", "must be a finite number > 0");
    if (gibbs_iterations < 0) Bad("gibbs_iterations", "must be >= 0");
    if (rejuvenation_tokens < 0) Bad("rejuvenation_tokens", "must be >= 0");
}

Lda::Lda(const LdaParams& params) : params_(params), rng_(params.seed) {
    params_.Validate();
    padded_topics_ = Padded(params_.topics);
    alpha_ = static_cast<float>(params_.alpha);
    beta_ = static_cast<float>(params_.beta);
    v_beta_ = static_cast<float>(params_.words) * beta_;
    const auto padded = static_cast<std::size_t>(padded_topics_);
    word_topic_.assign(static_cast<std::size_t>(params_.words) * padded, 0);
    topic_.assign(padded, 0);
    inv_topic_.assign(padded, 0.0f);
    for (int k = 0; k < params_.topics; ++k) inv_topic_[k] = Inverse(0, v_beta_);
    scratch_.assign(padded, 0.0f);
}

void Lda::SampleToken(std::int64_t token, std::size_t document) {
    const auto t = static_cast<std::size_t>(token);
    const auto padded = static_cast<std::size_t>(padded_topics_);
    std::int32_t* doc = doc_topic_.data() + document * padded;
    std::int32_t* word = word_topic_.data() + static_cast<std::size_t>(token_words_[t]) * padded;
    const int old = token_topics_[t];
    if (old >= 0) {
        --doc[old];
        --word[old];
        --topic_[old];
        inv_topic_[old] = Inverse(topic_[old], v_beta_);
    }
    const int k =
        internal::SampleTopic(doc, word, inv_topic_.data(), padded_topics_, params_.topics, alpha_,
                              beta_, rng_.Uniform(), scratch_.data());
    token_topics_[t] = k;
    ++doc[k];
    ++word[k];
    ++topic_[k];
    inv_topic_[k] = Inverse(topic_[k], v_beta_);
}

void Lda::SweepDocument(std::size_t document, int passes) {
    const auto& doc = documents_[document];
    if (doc.length == 0 || passes == 0) return;
    internal::GlobalCounts counts;
    counts.word_topic = word_topic_.data();
    counts.topic = topic_.data();
    counts.inv = inv_topic_.data();
    counts.inverse_table = inverse_table_.data();
    counts.padded = padded_topics_;
    counts.topics = params_.topics;
    counts.alpha = alpha_;
    counts.beta = beta_;
    counts.v_beta = v_beta_;
    const auto begin = static_cast<std::size_t>(doc.begin);
    internal::SweepDocument(counts, doc_topic_.data() + document * padded_topics_,
                            token_words_.data() + begin, token_topics_.data() + begin,
                            static_cast<std::size_t>(doc.length), passes, rng_, scratch_.data());
}

DocumentId Lda::AddDocument(std::span<const int> words) {
    CheckWords(words, params_.words);
    const auto begin = static_cast<std::int64_t>(token_words_.size());
    const auto length = static_cast<std::int64_t>(words.size());
    const DocumentId id = next_id_++;
    documents_.push_back({id, begin, length});
    const std::size_t document = documents_.size() - 1;
    doc_topic_.resize(doc_topic_.size() + static_cast<std::size_t>(padded_topics_), 0);
    token_words_.insert(token_words_.end(), words.begin(), words.end());
    token_topics_.resize(token_words_.size(), -1);
    GrowInverseTable();
    // Sequential initialisation (each token drawn given every token before it), then G sweeps.
    SweepDocument(document, 1 + params_.gibbs_iterations);
    // Rejuvenation: a bounded uniform sample of earlier tokens is re-sampled.
    if (begin > 0) {
        for (int r = 0; r < params_.rejuvenation_tokens; ++r) {
            const auto token =
                static_cast<std::int64_t>(rng_.Below(static_cast<std::uint64_t>(begin)));
            const auto it =
                std::upper_bound(documents_.begin(), documents_.end(), token,
                                 [](std::int64_t t, const Document& doc) { return t < doc.begin; });
            SampleToken(token, static_cast<std::size_t>(it - documents_.begin()) - 1);
        }
    }
    return id;
}

std::vector<DocumentId> Lda::AddDocuments(std::span<const std::vector<int>> documents) {
    for (const auto& words : documents) CheckWords(words, params_.words);
    std::vector<DocumentId> ids;
    ids.reserve(documents.size());
    for (const auto& words : documents) ids.push_back(AddDocument(words));
    return ids;
}

void Lda::Sweep(int iterations) {
    if (iterations < 0) throw InvalidArgument("LDA sweep: negative number of iterations");
    for (int g = 0; g < iterations; ++g) {
        for (std::size_t d = 0; d < documents_.size(); ++d) {
            SweepDocument(d, 1);
        }
    }
}

std::size_t Lda::IndexOf(DocumentId id) const {
    const auto it =
        std::lower_bound(documents_.begin(), documents_.end(), id,
                         [](const Document& doc, DocumentId value) { return doc.id < value; });
    if (it == documents_.end() || it->id != id) {
        throw InvalidArgument("LDA: unknown document id " + std::to_string(id));
    }
    return static_cast<std::size_t>(it - documents_.begin());
}

bool Lda::Contains(DocumentId id) const {
    const auto it =
        std::lower_bound(documents_.begin(), documents_.end(), id,
                         [](const Document& doc, DocumentId value) { return doc.id < value; });
    return it != documents_.end() && it->id == id;
}

std::vector<DocumentId> Lda::DocumentIds() const {
    std::vector<DocumentId> ids;
    ids.reserve(documents_.size());
    for (const auto& doc : documents_) ids.push_back(doc.id);
    return ids;
}

void Lda::RemoveDocuments(std::span<const DocumentId> ids) {
    std::vector<char> remove(documents_.size(), 0);
    for (const DocumentId id : ids) remove[IndexOf(id)] = 1;  // throws before any change
    const auto padded = static_cast<std::size_t>(padded_topics_);
    std::vector<Document> kept_documents;
    std::vector<std::int32_t> kept_words, kept_topics, kept_doc_topic;
    kept_words.reserve(token_words_.size());
    kept_topics.reserve(token_topics_.size());
    for (std::size_t d = 0; d < documents_.size(); ++d) {
        const auto& doc = documents_[d];
        if (remove[d]) continue;
        kept_documents.push_back(
            {doc.id, static_cast<std::int64_t>(kept_words.size()), doc.length});
        const auto begin = static_cast<std::size_t>(doc.begin);
        const auto end = begin + static_cast<std::size_t>(doc.length);
        kept_words.insert(kept_words.end(), token_words_.begin() + begin,
                          token_words_.begin() + end);
        kept_topics.insert(kept_topics.end(), token_topics_.begin() + begin,
                           token_topics_.begin() + end);
        kept_doc_topic.insert(kept_doc_topic.end(), doc_topic_.begin() + d * padded,
                              doc_topic_.begin() + (d + 1) * padded);
    }
    documents_ = std::move(kept_documents);
    token_words_ = std::move(kept_words);
    token_topics_ = std::move(kept_topics);
    doc_topic_ = std::move(kept_doc_topic);
    RecomputeCounts();
}

void Lda::GrowInverseTable() {
    // Every count a topic can reach: 0 .. number of tokens.
    while (inverse_table_.size() <= token_words_.size()) {
        inverse_table_.push_back(
            Inverse(static_cast<std::int32_t>(inverse_table_.size()), v_beta_));
    }
}

void Lda::RecomputeCounts() {
    GrowInverseTable();
    const auto padded = static_cast<std::size_t>(padded_topics_);
    std::fill(word_topic_.begin(), word_topic_.end(), 0);
    std::fill(topic_.begin(), topic_.end(), 0);
    doc_topic_.assign(documents_.size() * padded, 0);
    for (std::size_t d = 0; d < documents_.size(); ++d) {
        const auto& doc = documents_[d];
        for (std::int64_t i = doc.begin; i < doc.begin + doc.length; ++i) {
            const auto t = static_cast<std::size_t>(i);
            const auto k = static_cast<std::size_t>(token_topics_[t]);
            ++doc_topic_[d * padded + k];
            ++word_topic_[static_cast<std::size_t>(token_words_[t]) * padded + k];
            ++topic_[k];
        }
    }
    for (int k = 0; k < params_.topics; ++k) inv_topic_[k] = Inverse(topic_[k], v_beta_);
}

FeatureMatrix Lda::Phi() const {
    const int topics = params_.topics;
    const int words = params_.words;
    const auto padded = static_cast<std::size_t>(padded_topics_);
    FeatureMatrix phi(topics, words);
    for (int k = 0; k < topics; ++k) {
        const double denominator = topic_[k] + words * params_.beta;
        for (int w = 0; w < words; ++w) {
            const auto n = word_topic_[static_cast<std::size_t>(w) * padded + k];
            phi(k, w) = static_cast<float>((n + params_.beta) / denominator);
        }
    }
    return phi;
}

std::vector<int> Lda::TopicCounts(DocumentId id) const {
    const std::size_t d = IndexOf(id);
    const auto padded = static_cast<std::size_t>(padded_topics_);
    return std::vector<int>(doc_topic_.begin() + d * padded,
                            doc_topic_.begin() + d * padded + params_.topics);
}

Vector Lda::Theta(DocumentId id) const {
    const auto counts = TopicCounts(id);
    const double length = static_cast<double>(documents_[IndexOf(id)].length);
    const double denominator = length + params_.topics * params_.alpha;
    Vector theta(params_.topics);
    for (int k = 0; k < params_.topics; ++k) {
        theta[k] = static_cast<float>((counts[k] + params_.alpha) / denominator);
    }
    return theta;
}

std::vector<int> Lda::TokenTopics(DocumentId id) const {
    const auto& doc = documents_[IndexOf(id)];
    return std::vector<int>(token_topics_.begin() + doc.begin,
                            token_topics_.begin() + doc.begin + doc.length);
}

std::vector<int> Lda::WordTopicCounts() const {
    const auto padded = static_cast<std::size_t>(padded_topics_);
    std::vector<int> counts(static_cast<std::size_t>(params_.words) * params_.topics);
    for (int w = 0; w < params_.words; ++w) {
        for (int k = 0; k < params_.topics; ++k) {
            counts[static_cast<std::size_t>(w) * params_.topics + k] =
                word_topic_[static_cast<std::size_t>(w) * padded + k];
        }
    }
    return counts;
}

std::vector<int> Lda::MostProbableTopic() const {
    const auto padded = static_cast<std::size_t>(padded_topics_);
    std::vector<int> best(static_cast<std::size_t>(params_.words), 0);
    for (int w = 0; w < params_.words; ++w) {
        double best_phi = -1.0;
        for (int k = 0; k < params_.topics; ++k) {
            const double phi =
                (word_topic_[static_cast<std::size_t>(w) * padded + k] + params_.beta) /
                (topic_[k] + params_.words * params_.beta);
            if (phi > best_phi) {
                best_phi = phi;
                best[w] = k;
            }
        }
    }
    return best;
}

Vector Lda::Infer(std::span<const int> words, Rng& rng, int iterations) const {
    CheckWords(words, params_.words);
    if (iterations < -1) throw InvalidArgument("LDA inference: negative number of iterations");
    if (iterations < 0) iterations = params_.gibbs_iterations;
    const auto padded = static_cast<std::size_t>(padded_topics_);
    std::vector<std::int32_t> doc(padded, 0);
    std::vector<int> topics(words.size(), -1);
    std::vector<float> scratch(padded);
    auto sample = [&](std::size_t i) {
        const std::int32_t* word = word_topic_.data() + static_cast<std::size_t>(words[i]) * padded;
        if (topics[i] >= 0) --doc[topics[i]];
        const int k =
            internal::SampleTopic(doc.data(), word, inv_topic_.data(), padded_topics_,
                                  params_.topics, alpha_, beta_, rng.Uniform(), scratch.data());
        topics[i] = k;
        ++doc[k];
    };
    for (int g = 0; g <= iterations; ++g) {
        for (std::size_t i = 0; i < words.size(); ++i) sample(i);
    }
    const double denominator = static_cast<double>(words.size()) + params_.topics * params_.alpha;
    Vector theta(params_.topics);
    for (int k = 0; k < params_.topics; ++k) {
        theta[k] = static_cast<float>((doc[k] + params_.alpha) / denominator);
    }
    return theta;
}

std::string Lda::CheckInvariants() const {
    const auto padded = static_cast<std::size_t>(padded_topics_);
    if (token_topics_.size() != token_words_.size()) return "token arrays differ in length";
    if (doc_topic_.size() != documents_.size() * padded) return "document counts have wrong size";
    std::vector<std::int32_t> doc(doc_topic_.size(), 0), word(word_topic_.size(), 0),
        topic(topic_.size(), 0);
    std::int64_t expected_begin = 0;
    for (std::size_t d = 0; d < documents_.size(); ++d) {
        const auto& document = documents_[d];
        if (document.begin != expected_begin) return "document " + std::to_string(d) + " begin";
        if (d > 0 && document.id <= documents_[d - 1].id) return "document ids not increasing";
        if (document.id >= next_id_) return "document id beyond next id";
        expected_begin += document.length;
        for (std::int64_t i = document.begin; i < document.begin + document.length; ++i) {
            const auto t = static_cast<std::size_t>(i);
            const int w = token_words_[t];
            const int k = token_topics_[t];
            if (w < 0 || w >= params_.words) return "token " + std::to_string(i) + ": bad word";
            if (k < 0 || k >= params_.topics) return "token " + std::to_string(i) + ": bad topic";
            ++doc[d * padded + static_cast<std::size_t>(k)];
            ++word[static_cast<std::size_t>(w) * padded + static_cast<std::size_t>(k)];
            ++topic[static_cast<std::size_t>(k)];
        }
    }
    if (expected_begin != static_cast<std::int64_t>(token_words_.size())) {
        return "documents do not cover every token";
    }
    if (doc != doc_topic_) return "n[d][k] disagrees with the token topics";
    if (word != word_topic_) return "n[w][k] disagrees with the token topics";
    if (topic != topic_) return "n[k] disagrees with the token topics";
    for (int k = 0; k < padded_topics_; ++k) {
        const float expected = k < params_.topics ? Inverse(topic_[k], v_beta_) : 0.0f;
        if (inv_topic_[k] != expected)
            return "1/(n[k] + V beta) stale for topic " + std::to_string(k);
    }
    return "";
}

void Lda::Save(ByteWriter& out) const {
    out.Header(kTag, kVersion);
    out.Put<std::int32_t>(params_.words);
    out.Put<std::int32_t>(params_.topics);
    out.Put<double>(params_.alpha);
    out.Put<double>(params_.beta);
    out.Put<std::int32_t>(params_.gibbs_iterations);
    out.Put<std::int32_t>(params_.rejuvenation_tokens);
    out.Put<std::uint64_t>(params_.seed);
    out.Put<std::int64_t>(next_id_);
    std::vector<std::int64_t> ids, lengths;
    for (const auto& doc : documents_) {
        ids.push_back(doc.id);
        lengths.push_back(doc.length);
    }
    out.PutArray<std::int64_t>(ids);
    out.PutArray<std::int64_t>(lengths);
    out.PutArray<std::int32_t>(token_words_);
    out.PutArray<std::int32_t>(token_topics_);
    const auto state = rng_.State();
    out.PutArray<std::uint64_t>(state);
}

Lda Lda::Load(ByteReader& in) {
    in.ExpectHeader(kTag, kVersion);
    LdaParams params;
    params.words = in.Get<std::int32_t>();
    params.topics = in.Get<std::int32_t>();
    params.alpha = in.Get<double>();
    params.beta = in.Get<double>();
    params.gibbs_iterations = in.Get<std::int32_t>();
    params.rejuvenation_tokens = in.Get<std::int32_t>();
    params.seed = in.Get<std::uint64_t>();
    try {
        params.Validate();
    } catch (const InvalidArgument& error) {
        in.Fail(error.what());
    }
    const auto padded = static_cast<std::uint64_t>(Padded(params.topics));
    if (static_cast<std::uint64_t>(params.words) * padded > kMaxLoadedWordCounts) {
        in.Fail("LDA: implausibly many words x topics");
    }
    Lda model(params);
    model.next_id_ = in.Get<std::int64_t>();
    const auto ids = in.GetArray<std::int64_t>();
    if (ids.size() * padded > kMaxLoadedDocumentCounts) {
        in.Fail("LDA: implausibly many documents x topics");
    }
    const auto lengths = in.GetArray<std::int64_t>();
    model.token_words_ = in.GetArray<std::int32_t>();
    model.token_topics_ = in.GetArray<std::int32_t>();
    const auto state = in.GetArray<std::uint64_t>();
    if (ids.size() != lengths.size()) in.Fail("LDA: document ids and lengths differ in number");
    if (model.token_words_.size() != model.token_topics_.size()) {
        in.Fail("LDA: token words and topics differ in number");
    }
    if (state.size() != 4) in.Fail("LDA: generator state is not 4 words");
    std::int64_t begin = 0;
    for (std::size_t d = 0; d < ids.size(); ++d) {
        if (lengths[d] < 0 || (d > 0 && ids[d] <= ids[d - 1]) || ids[d] < 0 ||
            ids[d] >= model.next_id_) {
            in.Fail("LDA: document table is inconsistent");
        }
        // Compared before adding: a length near 2^63 would overflow begin.
        if (lengths[d] > static_cast<std::int64_t>(model.token_words_.size()) - begin) {
            in.Fail("LDA: documents claim more tokens than stored");
        }
        model.documents_.push_back({ids[d], begin, lengths[d]});
        begin += lengths[d];
    }
    if (begin != static_cast<std::int64_t>(model.token_words_.size())) {
        in.Fail("LDA: documents claim fewer tokens than stored");
    }
    for (std::size_t t = 0; t < model.token_words_.size(); ++t) {
        if (model.token_words_[t] < 0 || model.token_words_[t] >= params.words ||
            model.token_topics_[t] < 0 || model.token_topics_[t] >= params.topics) {
            in.Fail("LDA: token " + std::to_string(t) + " has a word or topic out of range");
        }
    }
    model.RecomputeCounts();
    model.rng_.SetState({state[0], state[1], state[2], state[3]});
    return model;
}

FeatureMatrix TopicVectors(const FeatureMatrix& phi, const FeatureMatrix& words) {
    if (phi.cols() != words.rows()) {
        throw InvalidArgument("topic vectors: phi has " + std::to_string(phi.cols()) +
                              " words, the dictionary " + std::to_string(words.rows()));
    }
    FeatureMatrix topics = phi * words;
    for (Eigen::Index k = 0; k < topics.rows(); ++k) {
        const float sum = topics.row(k).sum();
        if (sum != 0.0f) topics.row(k) /= sum;
    }
    return topics;
}

}  // namespace oe3d::topics
