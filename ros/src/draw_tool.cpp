// oe3d_ros_draw: a picture of the markers the node publishes for a scene (docs/ros.md),
// headless: publishes SCENE (an organized PCD) on the node's cloud topic, waits for the
// MarkerArray of that cloud and draws its LINE_LIST and TEXT_VIEW_FACING markers over the scene
// as its camera saw it (marker_drawing.h).
//
//   oe3d_ros_draw SCENE --out PNG [--cloud-topic T] [--markers-topic T]
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>

#include "cloud_message.h"
#include "marker_drawing.h"
#include "ros_conversions.h"

namespace {

using namespace oe3d::ros_node;

std::mutex lock;
std::condition_variable arrived;
visualization_msgs::MarkerArrayConstPtr received;

void OnMarkers(const visualization_msgs::MarkerArrayConstPtr& markers) {
    std::lock_guard<std::mutex> guard(lock);
    received = markers;
    arrived.notify_all();
}

// A marker's point in the cloud's frame (its pose applied: rotation by the quaternion, then
// the position).
std::array<double, 3> Place(const geometry_msgs::Pose& pose, const geometry_msgs::Point& p) {
    const auto& q = pose.orientation;
    const double w = q.w, x = q.x, y = q.y, z = q.z;
    const double vx = p.x, vy = p.y, vz = p.z;
    // v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    const double tx = 2 * (y * vz - z * vy), ty = 2 * (z * vx - x * vz), tz = 2 * (x * vy - y * vx);
    return {vx + w * tx + (y * tz - z * ty) + pose.position.x,
            vy + w * ty + (z * tx - x * tz) + pose.position.y,
            vz + w * tz + (x * ty - y * tx) + pose.position.z};
}

std::array<double, 3> Rgb(const std_msgs::ColorRGBA& c) { return {c.r, c.g, c.b}; }

}  // namespace

int main(int argc, char** argv) {
    ros::init(argc, argv, "oe3d_ros_draw", ros::init_options::AnonymousName);
    std::string scene, out, cloud_topic = "/camera/depth_registered/points",
                            markers_topic = "/oe3d_ros/markers";
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const bool value = i + 1 < argc;
        if (arg == "--out" && value) {
            out = argv[++i];
        } else if (arg == "--cloud-topic" && value) {
            cloud_topic = argv[++i];
        } else if (arg == "--markers-topic" && value) {
            markers_topic = argv[++i];
        } else if (!arg.empty() && arg[0] != '-' && scene.empty()) {
            scene = arg;
        } else {
            scene.clear();
            break;
        }
    }
    if (scene.empty() || out.empty()) {
        std::fprintf(
            stderr, "usage: oe3d_ros_draw SCENE --out PNG [--cloud-topic T] [--markers-topic T]\n");
        return 2;
    }
    try {
        sensor_msgs::PointCloud2 cloud = ToMessage(EncodeCloudFile(scene));
        cloud.header.frame_id = "camera_rgb_optical_frame";
        ros::NodeHandle handle;
        ros::Publisher publisher = handle.advertise<sensor_msgs::PointCloud2>(cloud_topic, 1);
        ros::Subscriber subscriber = handle.subscribe(markers_topic, 1, OnMarkers);
        ros::AsyncSpinner spinner(1);
        spinner.start();
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
        while (publisher.getNumSubscribers() == 0 || subscriber.getNumPublishers() == 0) {
            if (!ros::ok() || std::chrono::steady_clock::now() > deadline) {
                throw std::runtime_error("no node on " + cloud_topic + " and " + markers_topic);
            }
            ros::Duration(0.05).sleep();
        }
        cloud.header.stamp = ros::Time::now();
        publisher.publish(cloud);
        std::unique_lock<std::mutex> wait(lock);
        if (!arrived.wait_for(wait, std::chrono::seconds(30), [&] {
                return received && !received->markers.empty() &&
                       received->markers.front().header.stamp == cloud.header.stamp;
            })) {
            throw std::runtime_error("no markers for the cloud within 30 s");
        }
        std::vector<DrawnSegment> segments;
        std::vector<DrawnText> texts;
        for (const auto& marker : received->markers) {
            if (marker.action != visualization_msgs::Marker::ADD) continue;
            if (marker.type == visualization_msgs::Marker::LINE_LIST) {
                for (std::size_t i = 0; i + 1 < marker.points.size(); i += 2) {
                    segments.push_back({Place(marker.pose, marker.points[i]),
                                        Place(marker.pose, marker.points[i + 1]),
                                        Rgb(marker.color)});
                }
            } else if (marker.type == visualization_msgs::Marker::TEXT_VIEW_FACING) {
                texts.push_back(
                    {Place(marker.pose, geometry_msgs::Point()), marker.text, Rgb(marker.color)});
            }
        }
        DrawMarkers(scene, segments, texts, out);
        std::printf("%s: %zu segments, %zu labels\n", out.c_str(), segments.size(), texts.size());
    } catch (const std::exception& error) {
        std::fprintf(stderr, "oe3d_ros_draw: %s\n", error.what());
        return 1;
    }
    return 0;
}
