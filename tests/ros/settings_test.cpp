#include "settings.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <regex>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/scene/segmentation.h"
#include "segmentation_settings.h"

namespace oe3d::ros_node {
namespace {

Settings WithMemory() {
    Settings settings;
    settings.Set("memory", std::string("kitchen.oe3d"));
    return settings;
}

std::string Output(const std::string& command) {
    std::string output;
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
    if (!pipe) return output;
    std::array<char, 4096> buffer;
    while (std::fgets(buffer.data(), buffer.size(), pipe.get())) output += buffer.data();
    return output;
}

TEST(Settings, DefaultsAreTheLibrarysSegmentationParams) {
    const scene::SegmentationParams mine = SegmentationOf(WithMemory());
    const scene::SegmentationParams library;
    EXPECT_EQ(mine.up, library.up);
    EXPECT_EQ(mine.max_plane_angle_deg, library.max_plane_angle_deg);
    EXPECT_EQ(mine.plane_distance, library.plane_distance);
    EXPECT_EQ(mine.min_height, library.min_height);
    EXPECT_EQ(mine.max_height, library.max_height);
    EXPECT_EQ(mine.segmenter, library.segmenter);
    EXPECT_EQ(mine.cluster_tolerance, library.cluster_tolerance);
    EXPECT_EQ(mine.convex.voxel_resolution, library.convex.voxel_resolution);
    EXPECT_EQ(mine.convex.seed_resolution, library.convex.seed_resolution);
    EXPECT_EQ(mine.convex.normal_importance, library.convex.normal_importance);
    EXPECT_EQ(mine.convex.colour_importance, library.convex.colour_importance);
    EXPECT_EQ(mine.convex.concavity_tolerance_deg, library.convex.concavity_tolerance_deg);
    EXPECT_EQ(mine.convex.sanity_criterion, library.convex.sanity_criterion);
    EXPECT_EQ(mine.convex.step_criterion, library.convex.step_criterion);
    EXPECT_EQ(mine.convex.step_tolerance, library.convex.step_tolerance);
    EXPECT_EQ(mine.convex.colour_threshold, library.convex.colour_threshold);
    EXPECT_EQ(mine.convex.min_segment_points, library.convex.min_segment_points);
    EXPECT_EQ(mine.min_cluster_size, library.min_cluster_size);
    EXPECT_EQ(mine.max_cluster_size, library.max_cluster_size);
    EXPECT_EQ(mine.seed, library.seed);
}

TEST(Settings, EachParameterSetsItsField) {
    Settings settings = WithMemory();
    settings.Set("plane_distance", 0.02);
    settings.Set("segmenter", std::string("euclidean"));
    settings.Set("min_segment_points", 120);
    settings.Set("sanity_criterion", false);
    settings.Set("up", std::string("0,0,1"));
    settings.Set("max_plane_angle", 30);  // an int for a double is taken
    const scene::SegmentationParams params = SegmentationOf(settings);
    EXPECT_EQ(params.plane_distance, 0.02f);
    EXPECT_EQ(params.segmenter, scene::Segmenter::kEuclidean);
    EXPECT_EQ(params.convex.min_segment_points, 120);
    EXPECT_FALSE(params.convex.sanity_criterion);
    EXPECT_EQ(params.up, Eigen::Vector3f(0, 0, 1));
    EXPECT_EQ(params.max_plane_angle_deg, 30.0f);
}

// Every message names the parameter (as ~name) and the problem.
void ExpectRejected(const std::string& name, const ParamValue& value, const std::string& words) {
    Settings settings = WithMemory();
    try {
        settings.Set(name, value);
        settings.Validate();
        ADD_FAILURE() << name << " = " << ParamText(value) << " was accepted";
    } catch (const InvalidArgument& error) {
        const std::string what = error.what();
        EXPECT_NE(what.find(words), std::string::npos) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
}

TEST(Settings, BadValuesAreOneLineNamingTheParameter) {
    ExpectRejected("no_such_parameter", 1, "~no_such_parameter: unknown");
    ExpectRejected("plane_distance", std::string("far"), "~plane_distance: expected a double");
    ExpectRejected("sanity_criterion", 1, "~sanity_criterion: expected a bool");
    ExpectRejected("plane_distance", -0.01, "plane_distance must be positive");
    ExpectRejected("segmenter", std::string("watershed"), "~segmenter");
    ExpectRejected("up", std::string("0,1"), "~up '0,1': expected three numbers");
    ExpectRejected("up", std::string("0,0,0"), "~up '0,0,0': must be a finite non-zero");
    ExpectRejected("unknown_threshold", -1.0, "~unknown_threshold must be 0 or more");
    ExpectRejected("threads", -2, "~threads must be in 0..1024");
    ExpectRejected("history", 0, "~history must be in 1..1000");
    ExpectRejected("cloud_topic", std::string(), "~cloud_topic must not be empty");
    ExpectRejected("min_cluster_size", 0, "min_cluster_size");
    Settings empty;
    EXPECT_THROW(empty.Validate(), InvalidArgument);  // no memory
}

TEST(Settings, DefaultsPrintAsPeopleWriteThem) {
    EXPECT_EQ(ParamText(double{0.0075f}), "0.0075");
    EXPECT_EQ(ParamText(double{0.006f}), "0.006");
    EXPECT_EQ(ParamText(45.0), "45");
    EXPECT_EQ(ParamText(true), "true");
    EXPECT_EQ(ParamText(std::string("convex")), "convex");
}

// The parameters named after a command-line option have its name (--max-plane-angle:
// max_plane_angle) and the default its --help prints: those of `oe3d scene recognize`, and for
// threads and timeout those of `oe3d serve`.
TEST(Settings, NamesAndDefaultsAreTheCommandLines) {
    const std::string recognize = Output(std::string(OE3D_CLI) + " scene recognize --help 2>&1");
    const std::string serve = Output(std::string(OE3D_CLI) + " serve --help 2>&1");
    ASSERT_NE(recognize.find("--max-plane-angle"), std::string::npos) << recognize;
    ASSERT_NE(serve.find("--timeout"), std::string::npos) << serve;
    int compared = 0;
    for (const ParamSpec& spec : ParamSpecs()) {
        if (spec.cli_option.rfind("--", 0) != 0) continue;
        std::string name = spec.cli_option.substr(2);
        for (char& c : name) c = c == '-' ? '_' : c;
        EXPECT_EQ(name, spec.name);
        const bool from_serve = spec.name == "threads" || spec.name == "timeout";
        const std::string& help = from_serve ? serve : recognize;
        // "  --plane-distance FLOAT=0.01 Table inlier band, metres" (CLI11 2.3; older versions
        // print "FLOAT [0.01]")
        const std::regex option("\\s" + spec.cli_option +
                                "\\s+[A-Z]+(=(\\S+)|\\s+\\[([^\\]]*)\\])?");
        std::smatch match;
        ASSERT_TRUE(std::regex_search(help, match, option)) << spec.cli_option << " not in\n"
                                                            << help;
        const std::string printed = match[2].matched   ? match[2].str()
                                    : match[3].matched ? match[3].str()
                                                       : "";
        const std::string mine = ParamText(spec.default_value);
        if (spec.type == ParamType::kDouble && !printed.empty()) {
            EXPECT_EQ(static_cast<float>(std::stod(printed)),
                      static_cast<float>(std::get<double>(spec.default_value)))
                << spec.name << ": --help prints " << printed << ", the node's default is " << mine;
        } else if (spec.type == ParamType::kBool) {
            EXPECT_EQ(printed == "1"   ? "true"
                      : printed == "0" ? "false"
                                       : printed,
                      mine)
                << spec.name;
        } else {
            EXPECT_EQ(printed, mine) << spec.name;
        }
        ++compared;
    }
    EXPECT_GE(compared, 20);
}

// docs/ros.md's table has a row per parameter with its type and default.
TEST(Settings, DocsListEveryParameter) {
    std::ifstream file(std::string(OE3D_SOURCE_TREE) + "/docs/ros.md");
    ASSERT_TRUE(file) << OE3D_SOURCE_TREE << "/docs/ros.md";
    const std::string text((std::istreambuf_iterator<char>(file)),
                           std::istreambuf_iterator<char>());
    for (const ParamSpec& spec : ParamSpecs()) {
        std::string row = "| `" + spec.name + "` | " + ParamTypeName(spec.type) + " | ";
        const std::string value = ParamText(spec.default_value);
        row += value.empty() ? "|" : value + " |";
        EXPECT_NE(text.find(row), std::string::npos) << "docs/ros.md has no row " << row;
    }
}

}  // namespace
}  // namespace oe3d::ros_node
