// Writes the seed corpora of the agent fuzz targets: small real agents of every method (and of
// the options that change what they save), taught synthetic views, as the inputs
// agent_inputs.h lays out. scripts/fuzz runs it before fuzzing:
//   oe3d_make_agent_seeds LOAD_CORPUS_DIR CACHES_CORPUS_DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "../tests/learning/legacy_agent.h"
#include "agent_inputs.h"
#include "oe3d/core/random.h"
#include "oe3d/features/colour.h"
#include "oe3d/features/esf.h"
#include "oe3d/learning/agent.h"
#include "oe3d/representation/method.h"

namespace oe3d::fuzz {
namespace {

namespace fs = std::filesystem;

// Dim: (rows, bins), non-negative rows summing to 1 like spin images.
FeatureMatrix Histograms(Rng& rng, int rows, int bins) {
    FeatureMatrix m(rows, bins);
    for (int r = 0; r < rows; ++r) {
        for (int b = 0; b < bins; ++b) m(r, b) = static_cast<float>(rng.Uniform());
        m.row(r) /= m.row(r).sum();
    }
    return m;
}

void Write(const fs::path& path, const std::vector<Bytes>& blobs) {
    std::vector<std::uint8_t> bytes;
    PutBlobs(bytes, blobs);
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// Teaches three categories of two views (one view without colour), saves the agent, then
// teaches one more view and saves again (the incremental updates have their own state).
void WriteSeeds(const std::string& name, const learning::AgentParams& params,
                const fs::path& load_dir, const fs::path& caches_dir) {
    Rng rng(7);
    const int bins = params.features.Bins();
    learning::Agent agent(params, Histograms(rng, 24, bins));
    Views views;
    for (int c = 0; c < 3; ++c) {
        std::vector<features::ViewFeatures> category(2);
        for (std::size_t i = 0; i < category.size(); ++i) {
            category[i].spin_images = Histograms(rng, 3 + c, bins);
            if (i == 0) category[i].colour = Histograms(rng, 1, features::kColourBins).row(0);
            if (params.ReadsEsf()) category[i].esf = Histograms(rng, 1, features::kEsfBins).row(0);
            category[i].radius = 0.05f + 0.01f * static_cast<float>(c + 2 * i);
        }
        agent.Teach("category " + std::to_string(c), category);
        views.push_back(std::move(category));
    }
    for (int round = 0; round < 2; ++round) {
        if (round == 1) {
            views[0].push_back({{}, Histograms(rng, 2, bins), {}, {}});
            if (params.ReadsEsf())
                views[0].back().esf = Histograms(rng, 1, features::kEsfBins).row(0);
            agent.Teach("category 0", std::span(&views[0].back(), 1));
        }
        ByteWriter state;
        ByteWriter caches;
        ByteWriter features;
        agent.Save(state);
        agent.SaveCaches(caches);
        PutViews(features, views);
        std::vector<std::uint8_t> counts;
        for (const auto& category : views) counts.push_back(std::uint8_t(category.size()));
        // A seed the targets refuse would start the fuzzer from nothing: load each back.
        ByteReader state_in(state.bytes(), name + " state");
        ByteReader caches_in(caches.bytes(), name + " caches");
        learning::Agent::Load(state_in, views);
        state_in = ByteReader(state.bytes(), name + " state");
        const auto restored = learning::Agent::LoadWithoutFeatures(
            state_in, caches_in, std::vector<int>(counts.begin(), counts.end()));
        if (restored) caches_in.ExpectEnd();
        const std::string file = name + "_" + std::to_string(round);
        Write(load_dir / file, {state.bytes(), features.bytes()});
        Write(caches_dir / file, {counts, state.bytes(), caches.bytes()});
        // The same agent in the layouts of the versions before the record of channels, which
        // an earlier oe3d wrote (those that can hold it: the colour channel on, or none).
        const bool any =
            params.colour_weight > 0.0 || params.esf_weight > 0.0 || params.size_weight > 0.0;
        if (any && !(params.colour_weight > 0.0)) continue;
        const std::uint32_t version = testing::LegacyStateVersion(params);
        const auto old_state = testing::LegacyState(agent, version);
        ByteReader old_in(old_state, name + " state v" + std::to_string(version));
        learning::Agent::Load(old_in, views);
        const std::string old_file = file + "_v" + std::to_string(version);
        Write(load_dir / old_file, {old_state, features.bytes()});
        if (!any && !(params.unknown_threshold > 0.0)) continue;  // caches without scales
        for (const std::uint32_t caches : {version == 4 ? 1u : version, 4u}) {
            const auto old_caches = testing::LegacyCaches(agent, caches);
            ByteReader state_old(old_state, name + " state");
            ByteReader caches_old(old_caches, name + " caches v" + std::to_string(caches));
            (void)learning::Agent::LoadWithoutFeatures(
                state_old, caches_old, std::vector<int>(counts.begin(), counts.end()));
            Write(caches_dir / (old_file + "_c" + std::to_string(caches)),
                  {counts, old_state, old_caches});
        }
    }
}

}  // namespace
}  // namespace oe3d::fuzz

int main(int argc, char** argv) try {
    namespace fs = std::filesystem;
    using oe3d::learning::AgentParams;
    if (argc != 3) {
        std::fprintf(stderr, "usage: oe3d_make_agent_seeds LOAD_CORPUS_DIR CACHES_CORPUS_DIR\n");
        return 2;
    }
    AgentParams small;
    small.features.image_width = 2;  // 15 bins
    small.method.shared_words = 6;
    small.method.topics = 3;
    small.method.specific_words = 3;
    small.method.gibbs_iterations = 3;
    small.method.rejuvenation_tokens = 8;
    small.method.kmeans_iterations = 5;
    std::vector<std::pair<std::string, std::function<void(AgentParams&)>>> variants = {
        {"", [](AgentParams&) {}},
        {"_colour_unknown",
         [](AgentParams& p) {
             p.colour_weight = 0.2;
             p.unknown_threshold = 1.5;
             p.k = 2;
         }},
    };
    for (const auto& method : oe3d::representation::MethodNames()) {
        for (const auto& [suffix, change] : variants) {
            AgentParams params = small;
            params.method.method = method;
            change(params);
            oe3d::fuzz::WriteSeeds(method + suffix, params, argv[1], argv[2]);
        }
    }
    // The options that change what a method saves or caches.
    std::vector<std::pair<std::string, std::function<void(AgentParams&)>>> options = {
        {"generic_most_probable",
         [](AgentParams& p) {
             p.method.method = "generic";
             p.method.topic_assignment = oe3d::representation::TopicAssignment::kMostProbableTopic;
         }},
        {"hybrid_bow_half_soft",
         [](AgentParams& p) {
             p.method.bow_shared_half = true;
             p.method.specific_neighbours = 2;
             p.method.dictionary_update = oe3d::representation::DictionaryUpdate::kSequential;
         }},
        {"local_lda_proportions",
         [](AgentParams& p) {
             p.method.method = "local-lda";
             p.method.local_space = oe3d::representation::LocalLdaSpace::kProportions;
         }},
        {"local_lda_words",
         [](AgentParams& p) {
             p.method.method = "local-lda";
             p.method.local_space = oe3d::representation::LocalLdaSpace::kWords;
             p.method.specific_neighbours = 2;
         }},
        // The channels' state and caches (OEAG / OEAC version 5 records which channels they hold).
        {"bow_esf_colour_size",
         [](AgentParams& p) {
             p.method.method = "bow";
             p.esf_weight = 1.0;
             p.colour_weight = 0.2;
             p.size_weight = 0.25;
         }},
        {"hybrid_size", [](AgentParams& p) { p.size_weight = 0.5; }},
    };
    for (const auto& [name, change] : options) {
        AgentParams params = small;
        change(params);
        oe3d::fuzz::WriteSeeds(name, params, argv[1], argv[2]);
    }
    return 0;
} catch (const oe3d::Error& error) {
    std::fprintf(stderr, "oe3d_make_agent_seeds: %s\n", error.what());
    return 1;
}
