// The C++ side of benchmarks/python/overhead.py: the library's own cost of teaching and
// recognizing one restaurant20 view, in the same setup and order as the script's Python side.
//
//   oe3d_python_overhead_reference RESTAURANT20 ITERATIONS
//
// Setup: a hybrid agent (defaults, one thread) over the spin images of the first 10 views of
// each of the 20 categories, every category taught those 10 views; the target is the first
// view of category 5 after them. Times, from the cloud in memory, `iterations` calls of features
// + Recognize, then `iterations` of features + Teach("probe") + Forget("probe"), each in CPU
// time of the thread. Prints one JSON line:
// {"category", "distance" (the last answer), "recognize_ms": [...], "teach_ms": [...]} (per
// call, milliseconds).
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/evaluation/cross_validation.h"
#include "oe3d/features/features.h"
#include "oe3d/io/cloud_file.h"
#include "oe3d/io/dataset.h"
#include "oe3d/learning/agent.h"

namespace {

// CPU time of the calling thread (the agent runs on it alone: threads = 1), which a shared
// machine's load inflates far less than wall time.
double ThreadMilliseconds() {
    timespec now{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return static_cast<double>(now.tv_sec) * 1e3 + static_cast<double>(now.tv_nsec) * 1e-6;
}

std::string Json(const std::vector<double>& values) {
    std::string text = "[";
    char number[32];
    for (std::size_t i = 0; i < values.size(); ++i) {
        std::snprintf(number, sizeof number, "%s%.6f", i > 0 ? ", " : "", values[i]);
        text += number;
    }
    return text + "]";
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s RESTAURANT20 ITERATIONS\n", argv[0]);
        return 2;
    }
    try {
        const int iterations = std::atoi(argv[2]);
        const auto dataset = oe3d::io::LoadDataset(argv[1]);
        const oe3d::learning::AgentParams params;
        std::vector<std::vector<oe3d::features::ViewFeatures>> taught(dataset.categories.size());
        std::vector<oe3d::features::ViewFeatures> all;
        oe3d::io::PointCloud target;
        for (const auto& view : dataset.views) {
            auto& mine = taught[static_cast<std::size_t>(view.category)];
            if (mine.size() < 10) {
                mine.push_back(oe3d::features::ExtractFeatures(oe3d::io::LoadCloud(view.path),
                                                               params.features));
                all.push_back(mine.back());
            } else if (target.empty() && view.category == 5) {
                target = oe3d::io::LoadCloud(view.path);
            }
        }
        oe3d::learning::Agent agent(params, oe3d::representation::StackPool(all));
        for (std::size_t c = 0; c < taught.size(); ++c)
            agent.Teach(dataset.categories[c], taught[c]);
        // The first recognition brings the stored representations up to date (both sides).
        (void)agent.Recognize(oe3d::features::ExtractFeatures(target, params.features));

        // Recognitions first (the stored representations stay up to date), then teachings.
        std::vector<double> recognize_ms, teach_ms;
        oe3d::learning::Recognition answer;
        for (int i = 0; i < iterations; ++i) {
            const double start = ThreadMilliseconds();
            answer = agent.Recognize(oe3d::features::ExtractFeatures(target, params.features));
            recognize_ms.push_back(ThreadMilliseconds() - start);
        }
        for (int i = 0; i < iterations; ++i) {
            const double start = ThreadMilliseconds();
            const auto view = oe3d::features::ExtractFeatures(target, params.features);
            agent.Teach("probe", {&view, 1});
            agent.Forget("probe");
            teach_ms.push_back(ThreadMilliseconds() - start);
        }
        std::printf(
            "{\"category\": \"%s\", \"distance\": %.17g, \"recognize_ms\": %s, "
            "\"teach_ms\": %s}\n",
            answer.category.c_str(), answer.distance, Json(recognize_ms).c_str(),
            Json(teach_ms).c_str());
        return 0;
    } catch (const oe3d::Error& error) {
        std::fprintf(stderr, "oe3d_python_overhead_reference: %s\n", error.what());
        return 1;
    }
}
