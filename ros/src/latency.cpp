// oe3d_ros_latency: the node's latency, from a cloud published to its objects message received,
// split by stage (experiments/ros_latency.sh starts roscore and the node and runs it).
//
//   oe3d_ros_latency SCENE [--count N] [--warmup W] [--cloud-topic T] [--objects-topic T]
//
// SCENE (an organized PCD) is published as a Kinect driver would publish it, one cloud at a
// time, each with a new stamp, the next once the previous one's objects arrived (so that no
// cloud waits behind another). Per cloud: the total (steady clock, publish call to message
// received), and the node's own stages from the message (queue, decode, segmentation, memory,
// recognition); "transport" is the rest: serialization, TCP over loopback, deserialization
// both ways, and the objects message. Prints the median, mean and 90th percentile of each, in ms.
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "cloud_message.h"
#include "oe3d_ros/Objects.h"
#include "ros_conversions.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Sample {
    double total = 0, queue = 0, decode = 0, segmentation = 0, memory = 0, recognition = 0;
    std::size_t objects = 0;
};

std::mutex lock;
std::condition_variable arrived;
oe3d_ros::ObjectsConstPtr received;
Clock::time_point received_at;

void OnObjects(const oe3d_ros::ObjectsConstPtr& objects) {
    std::lock_guard<std::mutex> guard(lock);
    received = objects;
    received_at = Clock::now();
    arrived.notify_all();
}

void Row(const char* name, std::vector<double> values) {
    std::sort(values.begin(), values.end());
    double sum = 0;
    for (double v : values) sum += v;
    const double n = static_cast<double>(values.size());
    const auto at = [&](double q) {
        return values[std::min(values.size() - 1, static_cast<std::size_t>(q * n))];
    };
    std::printf("%-14s %8.1f %8.1f %8.1f\n", name, at(0.5), sum / n, at(0.9));
}

}  // namespace

int main(int argc, char** argv) {
    ros::init(argc, argv, "oe3d_ros_latency", ros::init_options::AnonymousName);
    std::string scene, cloud_topic = "/camera/depth_registered/points",
                       objects_topic = "/oe3d_ros/objects";
    int count = 30, warmup = 3;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const bool value = i + 1 < argc;
        if (arg == "--count" && value) {
            count = std::stoi(argv[++i]);
        } else if (arg == "--warmup" && value) {
            warmup = std::stoi(argv[++i]);
        } else if (arg == "--cloud-topic" && value) {
            cloud_topic = argv[++i];
        } else if (arg == "--objects-topic" && value) {
            objects_topic = argv[++i];
        } else if (!arg.empty() && arg[0] != '-' && scene.empty()) {
            scene = arg;
        } else {
            std::fprintf(stderr,
                         "usage: oe3d_ros_latency SCENE [--count N] [--warmup W] "
                         "[--cloud-topic T] [--objects-topic T]\n");
            return 2;
        }
    }
    if (scene.empty() || count < 1 || warmup < 0) {
        std::fprintf(stderr, "oe3d_ros_latency: a scene and --count >= 1 are needed\n");
        return 2;
    }
    sensor_msgs::PointCloud2 cloud;
    try {
        cloud = oe3d::ros_node::ToMessage(oe3d::ros_node::EncodeCloudFile(scene));
    } catch (const std::exception& error) {
        std::fprintf(stderr, "oe3d_ros_latency: %s\n", error.what());
        return 1;
    }
    cloud.header.frame_id = "camera_rgb_optical_frame";
    ros::NodeHandle handle;
    ros::Publisher publisher = handle.advertise<sensor_msgs::PointCloud2>(cloud_topic, 1);
    ros::Subscriber subscriber =
        handle.subscribe(objects_topic, 1, OnObjects, ros::TransportHints().tcpNoDelay());
    ros::AsyncSpinner spinner(1);
    spinner.start();
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (ros::ok() &&
           (publisher.getNumSubscribers() == 0 || subscriber.getNumPublishers() == 0)) {
        if (Clock::now() > deadline) {
            std::fprintf(stderr, "oe3d_ros_latency: no node on %s and %s within 30 s\n",
                         cloud_topic.c_str(), objects_topic.c_str());
            return 1;
        }
        ros::Duration(0.05).sleep();
    }
    std::vector<Sample> samples;
    for (int i = 0; i < warmup + count && ros::ok(); ++i) {
        cloud.header.stamp = ros::Time::now();
        {
            std::lock_guard<std::mutex> guard(lock);
            received.reset();
        }
        const auto sent = Clock::now();
        publisher.publish(cloud);
        std::unique_lock<std::mutex> wait(lock);
        const bool ok = arrived.wait_for(wait, std::chrono::seconds(20), [&] {
            return received && received->header.stamp == cloud.header.stamp;
        });
        if (!ok) {
            std::fprintf(stderr, "oe3d_ros_latency: no answer for cloud %d within 20 s\n", i);
            return 1;
        }
        if (!received->status.empty()) {
            std::fprintf(stderr, "oe3d_ros_latency: the node did not segment the cloud: %s\n",
                         received->status.c_str());
            return 1;
        }
        if (i < warmup) continue;
        Sample s;
        s.total = std::chrono::duration<double, std::milli>(received_at - sent).count();
        s.queue = received->queue_ms;
        s.decode = received->decode_ms;
        s.segmentation = received->segmentation_ms;
        s.memory = received->memory_ms;
        s.recognition = received->recognition_ms;
        s.objects = received->objects.size();
        samples.push_back(s);
    }
    if (samples.empty()) return 1;
    const auto column = [&](double Sample::*field) {
        std::vector<double> v;
        for (const Sample& s : samples) v.push_back(s.*field);
        return v;
    };
    std::vector<double> transport;
    for (const Sample& s : samples) {
        transport.push_back(s.total - s.queue - s.decode - s.segmentation - s.memory -
                            s.recognition);
    }
    std::printf("%s: %u x %u, %zu objects, %zu clouds (after %d warm-up)\n", scene.c_str(),
                cloud.width, cloud.height, samples.front().objects, samples.size(), warmup);
    std::printf("%-14s %8s %8s %8s\n", "stage (ms)", "median", "mean", "p90");
    Row("total", column(&Sample::total));
    Row("transport", transport);
    Row("queue", column(&Sample::queue));
    Row("decode", column(&Sample::decode));
    Row("segmentation", column(&Sample::segmentation));
    Row("memory", column(&Sample::memory));
    Row("recognition", column(&Sample::recognition));
    return 0;
}
