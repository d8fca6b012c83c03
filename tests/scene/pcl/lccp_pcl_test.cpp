// PCL 1.13's supervoxels + LCCP (pcl::SupervoxelClustering, pcl::LCCPSegmentation; Stein et
// al., CVPR 2014) as the peer of our convex segmenter on the 45 mOSD learn scenes (test only;
// PCL is never linked into the library). Both segment the same object points (our table plane
// and hull); segments under min_cluster_size points are dropped from both; both are scored per
// part and per object at IoU >= 0.5.
//
//   build/tests/scene/oe3d_scene_pcl_tests --gtest_filter='LccpPeer.*'
#include <gtest/gtest.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include <cstdio>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "oe3d/io/cloud_file.h"
#include "oe3d/scene/evaluation.h"
#include "oe3d/scene/segmentation.h"
#include "test_data.h"

namespace oe3d::scene {
namespace {

// CPU time of the calling thread, milliseconds (the machine is shared: wall time is not the
// figure to read). Both segmenters run on one thread.
double ThreadMilliseconds() {
    timespec now{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return static_cast<double>(now.tv_sec) * 1e3 + static_cast<double>(now.tv_nsec) * 1e-6;
}

struct LccpSettings {
    const char* name;
    float concavity_deg;
    std::uint32_t k_factor;  // 1 = extended convexity
};

struct Sums {
    int labelled = 0, judged = 0, recovered = 0, matched = 0;
    void Add(const SegmentationScore& s) {
        labelled += s.labelled;
        judged += s.judged;
        recovered += s.recovered;
        matched += s.matched;
    }
    double Precision() const { return judged > 0 ? static_cast<double>(matched) / judged : 1.0; }
    double Recall() const { return labelled > 0 ? static_cast<double>(recovered) / labelled : 1.0; }
};

// PCL's segments of scene[candidates], as scene indices, min_size points or more.
std::vector<std::vector<int>> PclLccp(const io::PointCloud& scene,
                                      const std::vector<int>& candidates,
                                      const LccpSettings& settings, int min_size) {
    pcl::PointCloud<pcl::PointXYZRGBA>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZRGBA>);
    cloud->reserve(candidates.size());
    for (int i : candidates) {
        pcl::PointXYZRGBA p;
        const auto& q = scene.points[static_cast<std::size_t>(i)];
        p.x = q.x();
        p.y = q.y();
        p.z = q.z();
        if (scene.has_colour()) {
            const auto& c = scene.colours[static_cast<std::size_t>(i)];
            p.r = c[0];
            p.g = c[1];
            p.b = c[2];
        }
        p.a = 255;
        cloud->push_back(p);
    }
    // PCL's example_lccp_segmentation defaults: voxel 0.0075, seed 0.03, importances
    // colour 0 / spatial 1 / normal 4, no single-camera transform, sanity criterion on,
    // smoothness check off, min segment 3 supervoxels.
    pcl::SupervoxelClustering<pcl::PointXYZRGBA> supervoxels(0.0075f, 0.03f);
    supervoxels.setUseSingleCameraTransform(false);
    supervoxels.setInputCloud(cloud);
    supervoxels.setColorImportance(0.0f);
    supervoxels.setSpatialImportance(1.0f);
    supervoxels.setNormalImportance(4.0f);
    std::map<std::uint32_t, pcl::Supervoxel<pcl::PointXYZRGBA>::Ptr> clusters;
    supervoxels.extract(clusters);
    std::multimap<std::uint32_t, std::uint32_t> adjacency;
    supervoxels.getSupervoxelAdjacency(adjacency);
    pcl::LCCPSegmentation<pcl::PointXYZRGBA> lccp;
    lccp.setConcavityToleranceThreshold(settings.concavity_deg);
    lccp.setSanityCheck(true);
    lccp.setSmoothnessCheck(false, 0.0075f, 0.03f, 0.1f);
    lccp.setKFactor(settings.k_factor);
    lccp.setMinSegmentSize(3);
    lccp.setInputSupervoxels(clusters, adjacency);
    lccp.segment();
    pcl::PointCloud<pcl::PointXYZL>::Ptr labelled = supervoxels.getLabeledCloud();
    lccp.relabelCloud(*labelled);
    std::map<std::uint32_t, std::vector<int>> by_label;
    for (std::size_t k = 0; k < labelled->size() && k < candidates.size(); ++k) {
        const std::uint32_t label = (*labelled)[k].label;
        if (label == 0) continue;  // no supervoxel
        by_label[label].push_back(candidates[k]);
    }
    std::vector<std::vector<int>> segments;
    for (auto& [label, members] : by_label) {
        if (static_cast<int>(members.size()) >= min_size) segments.push_back(std::move(members));
    }
    return segments;
}

Segmentation AsSegmentation(const Segmentation& table, std::vector<std::vector<int>> segments) {
    Segmentation result;
    result.plane = table.plane;
    for (auto& s : segments) {
        SegmentedObject object;
        std::sort(s.begin(), s.end());
        object.indices = std::move(s);
        result.objects.push_back(std::move(object));
    }
    return result;
}

// The 45 learn scenes: PCL LCCP at two settings beside our convex segmenter (defaults), per
// part and per object, with CPU time per scene: the table docs/scene.md reports.
TEST(LccpPeer, ConvexSegmenterBesidePclLccpOnTheMosdLearnScenes) {
    const auto root = OE3D_DATA_OR_SKIP("mosd_learn");
    const LccpSettings settings[] = {{"pcl-lccp-10deg-extended", 10.0f, 1},
                                     {"pcl-lccp-25deg", 25.0f, 0}};
    const SegmentationParams params;  // convex by default
    // [method][group] -> part, object
    std::map<std::string, std::map<std::string, std::pair<Sums, Sums>>> sums;
    std::map<std::string, double> milliseconds;
    for (int n = 0; n <= 44; ++n) {
        const std::string name = "learn" + std::to_string(n);
        const auto cloud = io::LoadCloud(root / (name + ".pcd"));
        const std::string group = MosdGroup(name + ".pcd");
        const auto score = [&](const std::string& method, const Segmentation& segmentation) {
            for (const std::string& g : {group, std::string("all")}) {
                auto& s = sums[method][g];
                s.first.Add(ScoreSegmentation(cloud, segmentation, 0.5, 1, LabelUnit::kPart));
                s.second.Add(ScoreSegmentation(cloud, segmentation, 0.5, 1, LabelUnit::kObject));
            }
        };
        double started = ThreadMilliseconds();
        const Segmentation ours = SegmentTableTop(cloud, params);
        milliseconds["ours-convex"] += ThreadMilliseconds() - started;
        score("ours-convex", ours);
        const auto candidates = ObjectPoints(cloud, ours.plane, ours.hull, params);
        for (const auto& setting : settings) {
            started = ThreadMilliseconds();
            auto segments = PclLccp(cloud, candidates, setting, params.min_cluster_size);
            milliseconds[setting.name] += ThreadMilliseconds() - started;
            score(setting.name, AsSegmentation(ours, std::move(segments)));
        }
    }
    std::printf("%-26s %-10s %8s %8s %8s %8s %10s\n", "method", "group", "part P", "part R",
                "obj P", "obj R", "CPU ms/scene");
    for (const auto& [method, groups] : sums) {
        for (const auto& [group, s] : groups) {
            std::printf("%-26s %-10s %8.3f %8.3f %8.3f %8.3f %10.1f\n", method.c_str(),
                        group.c_str(), s.first.Precision(), s.first.Recall(), s.second.Precision(),
                        s.second.Recall(), group == "all" ? milliseconds[method] / 45.0 : 0.0);
        }
    }
    // Ours (table plane included in its time; PCL's is supervoxels + LCCP only) against PCL:
    // far above PCL's defaults, and within 0.03 of its better setting per part (whose own
    // precision varies by about 0.02 from run to run: PCL's supervoxels are not deterministic).
    const auto& mine = sums["ours-convex"]["all"];
    const auto& defaults = sums["pcl-lccp-10deg-extended"]["all"];
    const auto& best = sums["pcl-lccp-25deg"]["all"];
    EXPECT_GT(mine.first.Precision(), defaults.first.Precision() + 0.2);
    EXPECT_GT(mine.first.Recall(), defaults.first.Recall());
    EXPECT_GE(mine.first.Recall(), best.first.Recall() - 0.03);
    EXPECT_GE(mine.first.Precision(), best.first.Precision() - 0.03);
    EXPECT_GE(mine.second.Recall(), best.second.Recall() - 0.03);
}

}  // namespace
}  // namespace oe3d::scene
