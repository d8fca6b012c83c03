#include "oe3d/representation/method.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <string>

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

const char* DictionaryUpdateName(DictionaryUpdate update) {
    return update == DictionaryUpdate::kRecluster ? "recluster" : "sequential";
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
    bool known = false;
    for (const auto& name : MethodNames()) known = known || name == method;
    if (!known) {
        Bad("method",
            "unknown method '" + method + "' (bow, lda, local-lda, generic, hybrid, race)");
    }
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
        if (value == "recluster") {
            dictionary_update = DictionaryUpdate::kRecluster;
        } else if (value == "sequential") {
            dictionary_update = DictionaryUpdate::kSequential;
        } else {
            Bad(name, Quoted(value) + " is not recluster or sequential");
        }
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

std::vector<std::string> MethodNames() {
    return {"bow", "lda", "local-lda", "generic", "hybrid", "race"};
}

bool NeedsPool(std::string_view method) { return method != "race"; }

std::unique_ptr<Method> CreateMethod(const MethodParams& params, const FeatureMatrix& pool) {
    params.Validate();
    if (params.method == "race") return detail::CreateRace(params);
    if (pool.rows() < params.shared_words) {
        throw InvalidInput("method " + params.method + ": the pool has " +
                           std::to_string(pool.rows()) + " spin images, fewer than the " +
                           std::to_string(params.shared_words) + " shared words");
    }
    if (!pool.allFinite()) throw InvalidInput("method " + params.method + ": pool is not finite");
    return detail::CreateHistogramMethod(params, &pool);
}

std::unique_ptr<Method> CreateEmptyMethod(const MethodParams& params) {
    params.Validate();
    if (params.method == "race") return detail::CreateRace(params);
    return detail::CreateHistogramMethod(params, nullptr);
}

}  // namespace oe3d::representation
