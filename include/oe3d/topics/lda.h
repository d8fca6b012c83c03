// Latent Dirichlet allocation over visual words with collapsed Gibbs sampling (Blei, Ng and
// Jordan, 2003; Griffiths and Steyvers, 2004), made incremental as in Kasaei, IROS 2019,
// section III-B: Canini, Shi and Griffiths' incremental Gibbs sampler (AISTATS 2009) without
// its batch phase. A document is the word indices of one object view.
//
//   AddDocument      the new document's tokens are initialised one by one by sampling from the
//                    conditional given the current counts, sampled for G sweeps, then a
//                    rejuvenation pass re-samples R tokens drawn uniformly (with replacement)
//                    from the earlier documents.
//   RemoveDocuments  forgets documents (a category forgotten), their counts with them.
//   Sweep            re-samples every token of every document (the paper's "update topics").
//   Infer            fold-in: samples an unseen document's topics with the global counts fixed.
//
// The conditional of token i (word w, document d) is the exact collapsed one,
//   p(z_i = k | rest) ~ (n[d][k] + alpha) (n[w][k] + beta) / (n[k] + V beta),
// sampled by one uniform draw against its cumulative sum. The sampling kernel has an AVX-512
// path (when compiled with __AVX512F__) and a scalar path that perform the same float
// operations in the same order, so results are bit-identical between them.
//
// All sampling uses the generator the model owns (seeded from params.seed, saved by Save), so
// the same sequence of calls gives the same model bit for bit.
//
// Threading: const members (Phi, Theta, Infer with a caller-owned Rng, ...) may be called from
// many threads at once; a non-const call must not overlap any other call.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/core/random.h"
#include "oe3d/core/types.h"

namespace oe3d::topics {

// Defaults are the paper's (alpha 1.0, beta 0.1, G 50, V 90, K 70).
struct LdaParams {
    int words = 90;                  // V: size of the dictionary
    int topics = 70;                 // K
    double alpha = 1.0;              // symmetric Dirichlet prior on topic proportions
    double beta = 0.1;               // symmetric Dirichlet prior on topic-word distributions
    int gibbs_iterations = 50;       // G: sweeps over a new document (and for Infer)
    int rejuvenation_tokens = 2000;  // R: earlier tokens re-sampled after each new document
    std::uint64_t seed = 1;

    // Throws InvalidArgument naming the field when a value cannot work.
    void Validate() const;
};

// A stable handle of a document: assigned in increasing order by AddDocument, never reused.
using DocumentId = std::int64_t;

class Lda {
  public:
    // An empty model. Throws InvalidArgument for bad params.
    explicit Lda(const LdaParams& params = {});

    // Adds one document (word indices, each in [0, V); may be empty) and samples it
    // incrementally as described above. Throws InvalidArgument for a word out of range.
    DocumentId AddDocument(std::span<const int> words);
    // Adds documents in order, each as AddDocument would.
    std::vector<DocumentId> AddDocuments(std::span<const std::vector<int>> documents);

    // Forgets documents; InvalidArgument for an unknown id (nothing is removed then).
    void RemoveDocuments(std::span<const DocumentId> ids);
    void RemoveDocument(DocumentId id) { RemoveDocuments(std::span<const DocumentId>(&id, 1)); }

    // `iterations` full Gibbs sweeps over every token of every document, in document order.
    void Sweep(int iterations);

    int NumDocuments() const { return static_cast<int>(documents_.size()); }
    std::int64_t NumTokens() const { return static_cast<std::int64_t>(token_words_.size()); }
    // Ids of the documents, in the order they were added.
    std::vector<DocumentId> DocumentIds() const;
    bool Contains(DocumentId id) const;
    const LdaParams& params() const { return params_; }

    // phi[k][w] = (n[w][k] + beta) / (n[k] + V beta). Dim: (topics, words); rows sum to 1.
    FeatureMatrix Phi() const;
    // n[d][k] of a stored document. Dim: (topics).
    std::vector<int> TopicCounts(DocumentId id) const;
    // theta[k] = (n[d][k] + alpha) / (N_d + K alpha). Dim: (topics); sums to 1.
    Vector Theta(DocumentId id) const;
    // The current topic of each token of a stored document, in word order. Dim: (N_d).
    std::vector<int> TokenTopics(DocumentId id) const;
    // n[w][k] over all documents. Dim: (words, topics).
    std::vector<int> WordTopicCounts() const;
    // For each word w, argmax_k phi[k][w] (ties: lowest k). Dim: (words).
    std::vector<int> MostProbableTopic() const;

    // Fold-in inference for an unseen document: its tokens are initialised sequentially and
    // sampled for `iterations` sweeps (-1 = G) with the model's counts fixed, drawing from
    // `rng`. Returns theta of the final state, Dim: (topics). The model is not changed.
    Vector Infer(std::span<const int> words, Rng& rng, int iterations = -1) const;

    // Recomputes every count from the token assignments and checks it against the stored
    // counts (and every index against its range). Returns "" when consistent, else a one-line
    // description of the first problem.
    std::string CheckInvariants() const;

    // Exact state (params, documents, token topics, generator), tag "OELD", version 1: a
    // loaded model continues bit for bit as the saved one would have.
    void Save(ByteWriter& out) const;
    // Throws FormatError for another tag, a newer version or inconsistent contents.
    static Lda Load(ByteReader& in);

  private:
    struct Document {
        DocumentId id;
        std::int64_t begin;   // first token in token_words_ / token_topics_
        std::int64_t length;  // N_d
    };

    std::size_t IndexOf(DocumentId id) const;  // InvalidArgument when unknown
    void RecomputeCounts();
    void GrowInverseTable();
    void SampleToken(std::int64_t token, std::size_t document);
    // `passes` sweeps over one document's tokens (a token with topic -1 is initialised).
    void SweepDocument(std::size_t document, int passes);

    LdaParams params_;
    int padded_topics_ = 0;  // topics rounded up to a multiple of 16 (SIMD lanes)
    float alpha_ = 0.0f;
    float beta_ = 0.0f;
    float v_beta_ = 0.0f;
    DocumentId next_id_ = 0;
    std::vector<Document> documents_;         // in order of addition (ids increasing)
    std::vector<std::int32_t> token_words_;   // Dim: (tokens)
    std::vector<std::int32_t> token_topics_;  // Dim: (tokens)
    std::vector<std::int32_t> doc_topic_;     // n[d][k]. Dim: (documents, padded_topics_)
    std::vector<std::int32_t> word_topic_;    // n[w][k]. Dim: (words, padded_topics_)
    std::vector<std::int32_t> topic_;         // n[k]. Dim: (padded_topics_)
    std::vector<float> inv_topic_;      // 1 / (n[k] + V beta), 0 in padding. Dim: (padded_topics_)
    std::vector<float> inverse_table_;  // 1 / (c + V beta) for c = 0 .. tokens. Dim: (tokens + 1)
    std::vector<float> scratch_;        // the sampler's cumulative sums. Dim: (padded_topics_)
    Rng rng_;
};

// The paper's spin-image-like topics (eq. 2): z_k = sum_w phi[k][w] * word_w, each normalised
// to sum to 1 (rows of zeros stay zero). Dim: phi (K, V), words (V, d) -> (K, d).
FeatureMatrix TopicVectors(const FeatureMatrix& phi, const FeatureMatrix& words);

}  // namespace oe3d::topics
