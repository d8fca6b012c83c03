// Teaches two categories from two views each and recognises a third view, through the
// installed library only. Usage: consumer VIEW_A1 VIEW_A2 VIEW_B1 VIEW_B2 QUERY
#include <oe3d/features/features.h>
#include <oe3d/io/cloud_file.h>
#include <oe3d/learning/agent.h>

#include <cstdio>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 6) {
        std::fprintf(stderr, "usage: consumer A1 A2 B1 B2 QUERY\n");
        return 2;
    }
    try {
        oe3d::learning::AgentParams params;
        params.method.method = "race";  // needs no pool
        oe3d::learning::Agent agent(params, oe3d::FeatureMatrix());
        auto features = [&](const char* path) {
            return oe3d::features::ExtractFeatures(oe3d::io::LoadCloud(path), params.features);
        };
        std::vector<oe3d::features::ViewFeatures> a{features(argv[1]), features(argv[2])};
        std::vector<oe3d::features::ViewFeatures> b{features(argv[3]), features(argv[4])};
        agent.Teach("a", a);
        agent.Teach("b", b);
        const auto answer = agent.Recognize(features(argv[5]));
        std::printf("%s %.6f\n", answer.category.c_str(), answer.distance);
        return 0;
    } catch (const oe3d::Error& error) {
        std::fprintf(stderr, "consumer: %s\n", error.what());
        return 1;
    }
}
