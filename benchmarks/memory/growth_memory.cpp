// Builds the memories of the memory growth benchmark (benchmarks/memory/growth.sh) through the
// library, and times a library open; the command-line timings are the script's.
//
//   oe3d_memory_growth build DATA_DIR OUT_DIR NAME --sizes 200,1000,5000,10000
//       [--categories 100] [--param name=value]...
//     A memory of `categories` categories over restaurant20 (category k shows the views of
//     dataset category k % 20; its instance j is view (j + 13 (k / 20)) of that category, so the
//     copies of a dataset category hold the views in other orders), pool = views 40-44 of each
//     dataset category, views 50-51 of each kept out (the script teaches and recognizes them).
//     It grows by one Teach per category per step (every category gets size / categories
//     instances), and after each step the file is copied to OUT_DIR/NAME_<size>.oe3d.
//     Features come from the evaluation feature cache ($XDG_CACHE_HOME/oe3d/features), computed
//     when absent. Prints one line per step: size, seconds of the step.
//   oe3d_memory_growth open MEMORY [--repeat 10]
//     Median wall ms of Memory::Open(kRead) + Refresh (ready to recognize).
//   oe3d_memory_growth dictionary DATA_DIR
//     One category dictionary update (recluster, sequential, summary) of a category of n views.
//   oe3d_memory_growth drift DATA_DIR [--documents 1000]
//     How far one teach moves the shared topic vectors against the gaps that would let an
//     exact incremental update keep stored generic histograms (docs/memory.md).
//   oe3d_memory_growth scales MEMORY
//     The channels' scales as the agent estimates them against every pair (docs/memory.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "learning/agent_probe.h"
#include "oe3d/core/parallel.h"
#include "oe3d/dictionary/incremental_kmeans.h"
#include "oe3d/dictionary/kmeans.h"
#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/memory/memory.h"
#include "oe3d/topics/lda.h"

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
}

std::vector<int> ParseSizes(const std::string& text) {
    std::vector<int> sizes;
    std::size_t at = 0;
    while (at < text.size()) {
        const std::size_t comma = text.find(',', at);
        sizes.push_back(std::stoi(text.substr(at, comma - at)));
        if (comma == std::string::npos) break;
        at = comma + 1;
    }
    return sizes;
}

int Build(int argc, char** argv) {
    if (argc < 5) {
        std::fprintf(stderr, "usage: build DATA_DIR OUT_DIR NAME --sizes A,B,.. [...]\n");
        return 2;
    }
    const std::filesystem::path data = argv[2];
    const std::filesystem::path out = argv[3];
    const std::string name = argv[4];
    std::vector<int> sizes = {200, 1000, 5000, 10000};
    int categories = 100;
    oe3d::learning::AgentParams params;
    for (int a = 5; a < argc; ++a) {
        const std::string arg = argv[a];
        if (arg == "--sizes" && a + 1 < argc) {
            sizes = ParseSizes(argv[++a]);
        } else if (arg == "--categories" && a + 1 < argc) {
            categories = std::stoi(argv[++a]);
        } else if (arg == "--param" && a + 1 < argc) {
            const std::string field = argv[++a];
            const auto eq = field.find('=');
            params.Set(field.substr(0, eq), field.substr(eq + 1));
        } else {
            std::fprintf(stderr, "unknown argument %s\n", arg.c_str());
            return 2;
        }
    }
    params.Validate();
    const auto dataset = oe3d::io::LoadDataset(data / "restaurant20");
    const int base = static_cast<int>(dataset.categories.size());
    auto view_path = [&](int c, int i) {
        const auto& category = dataset.categories[c];
        return data / "restaurant20" / category / (category + "_" + std::to_string(i) + ".pcd");
    };
    // The views each dataset category contributes: every view but the pool's (40-44) and the
    // held-out queries (50-51).
    std::vector<std::vector<int>> usable(base);
    for (const auto& view : dataset.views) {
        const std::string stem = view.path.stem().string();
        const int index = std::stoi(stem.substr(stem.rfind('_') + 1));
        if ((index >= 40 && index < 45) || index == 50 || index == 51) continue;
        usable[view.category].push_back(index);
    }
    for (auto& list : usable) std::sort(list.begin(), list.end());

    const auto extraction = params.Extraction();
    oe3d::evaluation::FeatureCache cache(oe3d::evaluation::DefaultCacheDir(), extraction.Key());
    std::map<std::pair<int, int>, oe3d::features::ViewFeatures> features;
    auto load = [&](int c, int i) -> const oe3d::features::ViewFeatures& {
        auto& slot = features[{c, i}];
        if (slot.spin_images.rows() == 0) {
            const auto path = view_path(c, i);
            const std::string hash = oe3d::evaluation::ViewContentHash(path);
            if (auto cached = cache.Load(hash)) {
                slot = std::move(*cached);
            } else {
                slot = oe3d::features::ExtractFeatures(oe3d::io::LoadCloud(path), extraction);
                cache.Store(hash, slot);
            }
        }
        return slot;
    };
    const auto start = Clock::now();
    std::vector<oe3d::features::ViewFeatures> pool_views;
    for (int c = 0; c < base; ++c) {
        for (int i = 40; i < 45; ++i) pool_views.push_back(load(c, i));
    }
    const auto pool = oe3d::representation::StackPool(pool_views);
    std::filesystem::create_directories(out);
    const auto work = out / (name + ".building.oe3d");
    std::filesystem::remove(work);
    auto memory = oe3d::memory::Memory::Create(work, params, pool, "restaurant20 views 40-44");
    std::printf("created %s in %.1f s\n", name.c_str(), Seconds(start));
    std::fflush(stdout);
    int per_category = 0;
    for (const int size : sizes) {
        const auto step = Clock::now();
        const int target = size / categories;
        for (int k = 0; k < categories; ++k) {
            const int c = k % base;
            const auto& list = usable[c];
            std::vector<oe3d::features::ViewFeatures> views;
            std::vector<std::string> sources;
            for (int j = per_category; j < target; ++j) {
                const int index = list[(j + 13 * (k / base)) % list.size()];
                views.push_back(load(c, index));
                sources.push_back(view_path(c, index).string());
            }
            if (views.empty()) continue;
            memory.Teach(dataset.categories[c] + "_" + std::to_string(k / base), views, sources);
        }
        per_category = target;
        const auto copy = out / (name + "_" + std::to_string(size) + ".oe3d");
        std::filesystem::remove(copy);
        std::filesystem::copy_file(work, copy);
        std::printf("%d %.1f\n", size, Seconds(step));
        std::fflush(stdout);
    }
    std::filesystem::remove(work);
    return 0;
}

int Open(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: open MEMORY [--repeat N]\n");
        return 2;
    }
    int repeat = 10;
    if (argc >= 5 && std::string(argv[3]) == "--repeat") repeat = std::stoi(argv[4]);
    std::vector<double> ms;
    for (int r = 0; r < repeat; ++r) {
        const auto start = Clock::now();
        auto memory = oe3d::memory::Memory::Open(argv[2], oe3d::memory::Mode::kRead);
        memory.Refresh();
        ms.push_back(1000.0 * Seconds(start));
    }
    std::sort(ms.begin(), ms.end());
    std::printf("%.2f\n", ms[ms.size() / 2]);
    return 0;
}

// The channels' scales as the agent estimates them (a sample of the pairs beyond 2^17) against
// every pair, and the wall time of each.
int Scales(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: scales MEMORY\n");
        return 2;
    }
    auto memory = oe3d::memory::Memory::Open(argv[2], oe3d::memory::Mode::kRead);
    const auto& agent = memory.agent();
    auto start = Clock::now();
    const auto sampled =
        oe3d::learning::detail::AgentProbe::ComputeScales(agent, std::int64_t{1} << 17);
    const double sampled_ms = 1000.0 * Seconds(start);
    start = Clock::now();
    const auto exact =
        oe3d::learning::detail::AgentProbe::ComputeScales(agent, std::int64_t{1} << 62);
    const double exact_ms = 1000.0 * Seconds(start);
    double worst = 0.0;
    double mean = 0.0;
    for (std::size_t c = 0; c < exact.category_spread.size(); ++c) {
        if (!(exact.category_spread[c] > 0.0)) continue;
        const double error = std::abs(sampled.category_spread[c] / exact.category_spread[c] - 1.0);
        worst = std::max(worst, error);
        mean += error / static_cast<double>(exact.category_spread.size());
    }
    std::printf(
        "instances %d sampled %d: shape %.6g / %.6g (%.2f%%), colour %.6g / %.6g (%.2f%%), "
        "spreads mean %.2f%% worst %.2f%%; %.0f ms sampled, %.0f ms every pair\n",
        agent.TotalInstances(), sampled.sampled ? 1 : 0, sampled.shape, exact.shape,
        100.0 * (sampled.shape / exact.shape - 1.0), sampled.colour, exact.colour,
        100.0 * (sampled.colour / exact.colour - 1.0), 100.0 * mean, 100.0 * worst, sampled_ms,
        exact_ms);
    return 0;
}

// The spin images of restaurant20's first `count` views in dataset order (category 0's, then
// 1's, ...), with the default extraction, through the evaluation feature cache.
std::vector<oe3d::FeatureMatrix> SpinImagesOfViews(const std::filesystem::path& data,
                                                   std::size_t count) {
    const auto dataset = oe3d::io::LoadDataset(data / "restaurant20");
    oe3d::learning::AgentParams params;
    oe3d::evaluation::FeatureCache cache(oe3d::evaluation::DefaultCacheDir(),
                                         params.Extraction().Key());
    std::vector<oe3d::FeatureMatrix> views;
    for (const auto& view : dataset.views) {
        if (views.size() >= count) break;
        const std::string hash = oe3d::evaluation::ViewContentHash(view.path);
        auto cached = cache.Load(hash);
        if (!cached) {
            cached = oe3d::features::ExtractFeatures(oe3d::io::LoadCloud(view.path),
                                                     params.Extraction());
            cache.Store(hash, *cached);
        }
        views.push_back(cached->spin_images);
    }
    return views;
}

// Can the paper's generic half be updated exactly without reading every stored spin image?
// A spin image keeps its nearest topic vector after a teach if the vectors moved by less than
// half the gap between its nearest two (Hamerly's bound: gap > 2 x the largest move). After
// `documents` views have been added to the shared LDA (the paper's parameters, the shared
// dictionary of 90 words k-means of every view's spin images, seed 1), ten more views are
// added one by one; for each, the largest move of a topic vector (summed since the first) and
// the share of spin images, and of views (their smallest gap), that the bound cannot keep.
int TopicDrift(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: drift DATA_DIR [--documents 1000]\n");
        return 2;
    }
    const std::size_t documents = argc >= 5 && std::string(argv[3]) == "--documents"
                                      ? static_cast<std::size_t>(std::stoul(argv[4]))
                                      : 1000;
    const std::vector<oe3d::FeatureMatrix> views = SpinImagesOfViews(argv[2], 100000);
    Eigen::Index rows = 0;
    for (const auto& view : views) rows += view.rows();
    oe3d::FeatureMatrix pool(rows, views.front().cols());
    Eigen::Index at = 0;
    for (const auto& view : views) {
        pool.middleRows(at, view.rows()) = view;
        at += view.rows();
    }
    oe3d::dictionary::KMeansParams kmeans;
    kmeans.clusters = 90;
    kmeans.threads = 0;
    const oe3d::FeatureMatrix words = oe3d::dictionary::KMeans(pool, kmeans).centres;
    std::vector<std::vector<int>> tokens;
    for (const auto& view : views)
        tokens.push_back(oe3d::dictionary::NearestCentres(words, view, 0));
    oe3d::topics::Lda lda{oe3d::topics::LdaParams{}};
    for (std::size_t d = 0; d < documents; ++d) lda.AddDocument(tokens[d % tokens.size()]);
    oe3d::FeatureMatrix vectors = oe3d::topics::TopicVectors(lda.Phi(), words);
    std::vector<float> gaps;      // every spin image's: second nearest - nearest distance
    std::vector<float> smallest;  // every view's smallest gap
    for (std::size_t v = 0; v < std::min(documents, views.size()); ++v) {
        float least = std::numeric_limits<float>::infinity();
        for (Eigen::Index r = 0; r < views[v].rows(); ++r) {
            Eigen::VectorXf d = (vectors.rowwise() - views[v].row(r)).rowwise().norm();
            std::partial_sort(d.data(), d.data() + 2, d.data() + d.size());
            gaps.push_back(d[1] - d[0]);
            least = std::min(least, d[1] - d[0]);
        }
        smallest.push_back(least);
    }
    std::sort(gaps.begin(), gaps.end());
    std::sort(smallest.begin(), smallest.end());
    const auto share_below = [](const std::vector<float>& sorted, double value) {
        return 100.0 *
               static_cast<double>(
                   std::lower_bound(sorted.begin(), sorted.end(), static_cast<float>(value)) -
                   sorted.begin()) /
               static_cast<double>(sorted.size());
    };
    std::printf(
        "%zu documents, %zu spin images; gap median %.3g; a view's smallest gap median %.3g\n",
        documents, gaps.size(), gaps[gaps.size() / 2], smallest[smallest.size() / 2]);
    double moved = 0.0;
    for (int t = 1; t <= 10; ++t) {
        lda.AddDocument(tokens[(documents + 37 * static_cast<std::size_t>(t)) % tokens.size()]);
        const oe3d::FeatureMatrix next = oe3d::topics::TopicVectors(lda.Phi(), words);
        const double step = (next - vectors).rowwise().norm().maxCoeff();
        moved += step;
        vectors = next;
        std::printf(
            "teach %d: largest move %.3g (since the first %.3g); not kept by the bound: %.1f%% "
            "of spin images, %.1f%% of views\n",
            t, step, moved, share_below(gaps, 2.0 * moved), share_below(smallest, 2.0 * moved));
    }
    return 0;
}

// The cost of one category dictionary update (hybrid's V^c = 70 words) of a dictionary made from
// n real views (restaurant20's first n views, in dataset order) when one more view is taught,
// for both rules: median wall ms of 5.
int Dictionary(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: dictionary DATA_DIR\n");
        return 2;
    }
    const std::vector<oe3d::FeatureMatrix> views = SpinImagesOfViews(argv[2], 201);
    for (const int n : {10, 50, 100, 200}) {
        if (static_cast<std::size_t>(n) >= views.size()) break;
        for (const auto& [rule, name] :
             {std::pair{oe3d::dictionary::UpdateRule::kRecluster, "recluster"},
              {oe3d::dictionary::UpdateRule::kSequential, "sequential"},
              {oe3d::dictionary::UpdateRule::kSummary, "summary"}}) {
            oe3d::dictionary::IncrementalKMeansParams kmeans;
            kmeans.rule = rule;
            std::vector<double> ms;
            const std::span<const oe3d::FeatureMatrix> earlier(views.data(), n);
            const std::span<const oe3d::FeatureMatrix> added(views.data() + n, 1);
            for (int r = 0; r < 5; ++r) {
                oe3d::dictionary::IncrementalKMeans dictionary(kmeans);
                dictionary.Create(earlier);
                const auto start = Clock::now();
                dictionary.Update(earlier, added);
                ms.push_back(1000.0 * Seconds(start));
            }
            std::sort(ms.begin(), ms.end());
            std::printf("%d views, %s: %.2f ms\n", n, name, ms[2]);
        }
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        if (argc >= 2 && std::string(argv[1]) == "build") return Build(argc, argv);
        if (argc >= 2 && std::string(argv[1]) == "open") return Open(argc, argv);
        if (argc >= 2 && std::string(argv[1]) == "scales") return Scales(argc, argv);
        if (argc >= 2 && std::string(argv[1]) == "dictionary") return Dictionary(argc, argv);
        if (argc >= 2 && std::string(argv[1]) == "drift") return TopicDrift(argc, argv);
        std::fprintf(stderr, "usage: oe3d_memory_growth build|open|dictionary|drift|scales ...\n");
        return 2;
    } catch (const std::exception& error) {
        std::fprintf(stderr, "oe3d_memory_growth: %s\n", error.what());
        return 1;
    }
}
