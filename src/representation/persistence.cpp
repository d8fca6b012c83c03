#include "persistence.h"

namespace oe3d::representation::detail {

void PutModelCaches(ByteWriter& out, const ModelCaches& caches) {
    out.PutMatrix(caches.topic_vectors);
    out.PutArray<std::int32_t>(caches.most_probable);
    PutList(out, caches.local_phi);
    PutList(out, caches.local_topic_vectors);
}

ModelCaches GetModelCaches(ByteReader& in) {
    ModelCaches caches;
    caches.topic_vectors = in.GetMatrix();
    caches.most_probable = in.GetArray<std::int32_t>();
    caches.local_phi = GetList<FeatureMatrix>(in);
    caches.local_topic_vectors = GetList<FeatureMatrix>(in);
    return caches;
}

void CheckTopicModel(const ByteReader& in, const topics::Lda& lda, const MethodParams& params,
                     std::span<const topics::DocumentId> documents) {
    const topics::LdaParams& saved = lda.params();
    if (saved.words != params.shared_words || saved.topics != params.topics ||
        saved.gibbs_iterations != params.gibbs_iterations) {
        in.Fail("topic model does not match the parameters");
    }
    for (const auto id : documents) {
        if (!lda.Contains(id)) in.Fail("an instance's document is not in its topic model");
    }
}

}  // namespace oe3d::representation::detail
