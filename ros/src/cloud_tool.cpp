// oe3d_ros_cloud: an organized cloud file (PCD or PLY) as the serialized sensor_msgs/PointCloud2
// a Kinect-class driver would publish (cloud_message.h's layout), or one of the bad clouds the
// node must survive, for writing bags (tests/ros/write_bag.py) and for the documentation.
//
//   oe3d_ros_cloud SCENE --out FILE [--stamp SECONDS] [--frame ID]
//                  [--bad empty|encoding|field-layout|unorganized|no-colour|no-finite-points]
//
// FILE holds the message's ROS serialization (what rosbag stores and genpy's deserialize reads).
#include <ros/serialization.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstdio>
#include <exception>
#include <fstream>
#include <string>

#include "cloud_message.h"
#include "ros_conversions.h"

namespace {

using namespace oe3d::ros_node;

int Usage() {
    std::fprintf(stderr,
                 "usage: oe3d_ros_cloud SCENE --out FILE [--stamp SECONDS] [--frame ID] [--bad "
                 "empty|encoding|field-layout|unorganized|no-colour|no-finite-points]\n");
    return 2;
}

CloudProblem ParseProblem(const std::string& name) {
    for (CloudProblem p :
         {CloudProblem::kEmpty, CloudProblem::kEncoding, CloudProblem::kFieldLayout,
          CloudProblem::kUnorganized, CloudProblem::kNoColour, CloudProblem::kNoFinitePoints}) {
        std::string spelled = ProblemName(p);
        for (char& c : spelled) c = c == ' ' ? '-' : c;
        if (spelled == name) return p;
    }
    throw std::invalid_argument("--bad " + name + ": unknown kind of bad cloud");
}

}  // namespace

int main(int argc, char** argv) {
    std::string scene, out, frame = "camera_rgb_optical_frame", bad;
    double stamp = 1.0;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const bool has_value = i + 1 < argc;
        if (arg == "--out" && has_value) {
            out = argv[++i];
        } else if (arg == "--stamp" && has_value) {
            stamp = std::stod(argv[++i]);
        } else if (arg == "--frame" && has_value) {
            frame = argv[++i];
        } else if (arg == "--bad" && has_value) {
            bad = argv[++i];
        } else if (!arg.empty() && arg[0] != '-' && scene.empty()) {
            scene = arg;
        } else {
            return Usage();
        }
    }
    if (scene.empty() || out.empty()) return Usage();
    try {
        EncodedCloud encoded = EncodeCloudFile(scene);
        if (!bad.empty()) encoded = MakeBadCloud(encoded, ParseProblem(bad));
        sensor_msgs::PointCloud2 message = ToMessage(encoded);
        message.header.frame_id = frame;
        message.header.stamp = ros::Time(stamp);
        const std::uint32_t size = ros::serialization::serializationLength(message);
        std::vector<std::uint8_t> bytes(size);
        ros::serialization::OStream stream(bytes.data(), size);
        ros::serialization::serialize(stream, message);
        std::ofstream file(out, std::ios::binary);
        file.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(size));
        if (!file) throw std::runtime_error(out + ": cannot write");
    } catch (const std::exception& error) {
        std::fprintf(stderr, "oe3d_ros_cloud: %s\n", error.what());
        return 1;
    }
    return 0;
}
