// oe3d_ros: the ROS 1 node that segments, recognizes and learns from a robot's RGB-D camera
// (docs/ros.md). It subscribes to an organized XYZ + RGB sensor_msgs/PointCloud2, segments each
// cloud and answers every object with a memory file as `oe3d scene recognize` does (pipeline.h),
// and publishes the objects (oe3d_ros/Objects) and their boxes and labels
// (visualization_msgs/MarkerArray); services teach, correct, forget, rename and list categories
// and send the objects' clouds.
//
// Latest-only queueing: the subscription's queue holds one cloud, and its callback only puts
// the cloud in a one-cloud slot (replacing one not yet taken: that one is dropped) for the
// worker thread, which segments and recognizes. A slow recognition therefore drops old clouds
// and answers the newest one next; it never builds a backlog. Services and the subscription are
// served by an AsyncSpinner's threads, so a teach is answered while a cloud is recognized.
//
// Bad clouds (pipeline.h's CloudProblem) are logged once per reason with the first such cloud's
// details (later ones at debug level), answered by an Objects message whose status says why,
// and the node goes on with the next cloud.
//
// This file is C++17 (Debian's ROS 1 headers are not C++20); the library is behind pipeline.h.
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "oe3d_ros/Forget.h"
#include "oe3d_ros/GetObjectClouds.h"
#include "oe3d_ros/LabelObject.h"
#include "oe3d_ros/ListCategories.h"
#include "oe3d_ros/Objects.h"
#include "oe3d_ros/Rename.h"
#include "pipeline.h"
#include "ros_conversions.h"
#include "settings.h"

namespace oe3d::ros_node {
namespace {

using Clock = std::chrono::steady_clock;

// Answers waiting to be sent per subscriber: latest-only applies to the input; an answer is
// never dropped for the next one (a bad cloud's answer comes right after a good one's).
constexpr std::uint32_t kOutputQueue = 10;

bool IsParameter(const std::string& name) {
    for (const ParamSpec& spec : ParamSpecs()) {
        if (spec.name == name) return true;
    }
    return false;
}

// The node's private parameters into Settings: every one that is set must be known and of
// its type. Throws InvalidArgument (through Settings) naming the parameter.
Settings ReadSettings(const ros::NodeHandle& private_handle) {
    Settings settings;
    std::vector<std::string> names;
    ros::param::getParamNames(names);
    const std::string prefix = private_handle.getNamespace() + "/";
    for (const std::string& full : names) {
        if (full.compare(0, prefix.size(), prefix) != 0) continue;
        std::string name = full.substr(prefix.size());
        const std::size_t slash = name.find('/');
        if (slash != std::string::npos) name = name.substr(0, slash);
        if (!IsParameter(name)) {
            std::string known;
            for (const ParamSpec& spec : ParamSpecs())
                known += (known.empty() ? "" : ", ") + spec.name;
            throw std::invalid_argument("parameter ~" + name + ": unknown (oe3d_ros reads " +
                                        known + ")");
        }
        XmlRpc::XmlRpcValue value;
        if (!private_handle.getParam(name, value)) continue;
        switch (value.getType()) {
            case XmlRpc::XmlRpcValue::TypeBoolean:
                settings.Set(name, static_cast<bool>(value));
                break;
            case XmlRpc::XmlRpcValue::TypeInt:
                settings.Set(name, static_cast<int>(value));
                break;
            case XmlRpc::XmlRpcValue::TypeDouble:
                settings.Set(name, static_cast<double>(value));
                break;
            case XmlRpc::XmlRpcValue::TypeString:
                settings.Set(name, static_cast<std::string>(value));
                break;
            default:
                throw std::invalid_argument("parameter ~" + name +
                                            ": a list or dictionary, expected a single value");
        }
    }
    settings.Validate();
    return settings;
}

std::uint64_t Nanoseconds(const ros::Time& stamp) { return stamp.toNSec(); }

ros::Time StampOf(std::uint64_t nanoseconds) {
    ros::Time stamp;
    stamp.fromNSec(nanoseconds);
    return stamp;
}

geometry_msgs::Point Point(const std::array<float, 3>& v) {
    geometry_msgs::Point p;
    p.x = v[0];
    p.y = v[1];
    p.z = v[2];
    return p;
}

// The scene pictures' colours (scene/render.h), one per object, grey for unknown objects.
std_msgs::ColorRGBA Colour(const ObjectResult& object) {
    static const float kPalette[7][3] = {
        {0.90f, 0.62f, 0.00f}, {0.34f, 0.71f, 0.91f}, {0.00f, 0.62f, 0.45f}, {0.94f, 0.89f, 0.26f},
        {0.00f, 0.45f, 0.70f}, {0.84f, 0.37f, 0.00f}, {0.80f, 0.47f, 0.65f}};
    std_msgs::ColorRGBA colour;
    colour.a = 1.0f;
    if (object.unknown) {
        colour.r = colour.g = colour.b = 0.75f;
        return colour;
    }
    const float* c = kPalette[static_cast<std::size_t>(object.index) % 7];
    colour.r = c[0];
    colour.g = c[1];
    colour.b = c[2];
    return colour;
}

// "2 mug 0.123" (index, category, distance), "2 unknown" without an answer.
std::string LabelText(const ObjectResult& object) {
    char text[200];
    if (object.answered) {
        std::snprintf(text, sizeof text, "%d %s %.3f", object.index, object.category.c_str(),
                      object.distance);
    } else {
        std::snprintf(text, sizeof text, "%d %s", object.index, object.category.c_str());
    }
    return text;
}

// Markers for RViz: a DELETEALL (the previous cloud's markers go), then per object the 12
// edges of its bounding box (namespace "boxes", LINE_LIST) and its label above the box
// ("labels", TEXT_VIEW_FACING), both with the object's index as id.
visualization_msgs::MarkerArray Markers(const std_msgs::Header& header, const SceneResult& result) {
    visualization_msgs::MarkerArray markers;
    visualization_msgs::Marker clear;
    clear.header = header;
    clear.action = visualization_msgs::Marker::DELETEALL;
    markers.markers.push_back(clear);
    for (const ObjectResult& object : result.objects) {
        visualization_msgs::Marker box;
        box.header = header;
        box.ns = "boxes";
        box.id = object.index;
        box.type = visualization_msgs::Marker::LINE_LIST;
        box.action = visualization_msgs::Marker::ADD;
        box.pose.orientation.w = 1.0;
        box.scale.x = 0.004;  // line width, metres
        box.color = Colour(object);
        const std::array<float, 3>& lo = object.min;
        const std::array<float, 3>& hi = object.max;
        const auto corner = [&](int i) {
            return Point(
                {(i & 1) ? hi[0] : lo[0], (i & 2) ? hi[1] : lo[1], (i & 4) ? hi[2] : lo[2]});
        };
        for (int i = 0; i < 8; ++i) {
            for (int axis = 1; axis < 8; axis <<= 1) {
                if (i & axis) continue;
                box.points.push_back(corner(i));
                box.points.push_back(corner(i | axis));
            }
        }
        markers.markers.push_back(box);

        visualization_msgs::Marker label;
        label.header = header;
        label.ns = "labels";
        label.id = object.index;
        label.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
        label.action = visualization_msgs::Marker::ADD;
        label.pose.orientation.w = 1.0;
        // Above the box's centre: along -y, the camera's up in an optical frame, when the box
        // is seen from a camera (z forward); the label's anchor is its centre.
        label.pose.position.x = 0.5 * (lo[0] + hi[0]);
        label.pose.position.y = lo[1] - 0.03;
        label.pose.position.z = 0.5 * (lo[2] + hi[2]);
        label.scale.z = 0.03;  // text height, metres
        label.color = Colour(object);
        label.text = LabelText(object);
        markers.markers.push_back(label);
    }
    return markers;
}

oe3d_ros::Objects ObjectsMessage(const std_msgs::Header& header, const SceneResult& result,
                                 double queue_ms) {
    oe3d_ros::Objects message;
    message.header = header;
    message.width = result.width;
    message.height = result.height;
    message.status = result.reason;
    for (int i = 0; i < 4; ++i)
        message.plane[static_cast<std::size_t>(i)] = result.plane[static_cast<std::size_t>(i)];
    message.table_points = static_cast<std::uint32_t>(result.table_points);
    for (const ObjectResult& object : result.objects) {
        oe3d_ros::Object o;
        o.index = static_cast<std::uint32_t>(object.index);
        o.category = object.category;
        o.unknown = object.unknown;
        o.answered = object.answered;
        o.distance = object.distance;
        o.normalised_distance = object.normalised_distance;
        o.nearest = object.nearest;
        o.points = static_cast<std::uint32_t>(object.points);
        o.centroid = Point(object.centroid);
        o.min = Point(object.min);
        o.max = Point(object.max);
        o.height = object.height;
        o.col_min = static_cast<std::uint32_t>(object.box[0]);
        o.row_min = static_cast<std::uint32_t>(object.box[1]);
        o.col_max = static_cast<std::uint32_t>(object.box[2]);
        o.row_max = static_cast<std::uint32_t>(object.box[3]);
        o.indices = object.indices;
        message.objects.push_back(std::move(o));
    }
    message.queue_ms = queue_ms;
    message.decode_ms = result.decode_ms;
    message.segmentation_ms = result.segmentation_ms;
    message.recognition_ms = result.recognition_ms;
    message.memory_ms = result.memory_ms;
    return message;
}

class Node {
  public:
    Node(ros::NodeHandle& handle, ros::NodeHandle& private_handle, const Settings& settings,
         Pipeline& pipeline)
        : pipeline_(pipeline) {
        objects_ = handle.advertise<oe3d_ros::Objects>(
            ros::names::resolve(settings.String("objects_topic")), kOutputQueue);
        markers_ = handle.advertise<visualization_msgs::MarkerArray>(
            ros::names::resolve(settings.String("markers_topic")), kOutputQueue);
        cloud_topic_ = ros::names::resolve(settings.String("cloud_topic"));
        clouds_ = handle.subscribe(cloud_topic_, 1, &Node::OnCloud, this,
                                   ros::TransportHints().tcpNoDelay());
        services_.push_back(private_handle.advertiseService("teach", &Node::OnTeach, this));
        services_.push_back(private_handle.advertiseService("correct", &Node::OnCorrect, this));
        services_.push_back(private_handle.advertiseService("forget", &Node::OnForget, this));
        services_.push_back(private_handle.advertiseService("rename", &Node::OnRename, this));
        services_.push_back(
            private_handle.advertiseService("list_categories", &Node::OnListCategories, this));
        services_.push_back(
            private_handle.advertiseService("get_object_clouds", &Node::OnGetObjectClouds, this));
    }

    const std::string& cloud_topic() const { return cloud_topic_; }
    std::string objects_topic() const { return objects_.getTopic(); }
    std::string markers_topic() const { return markers_.getTopic(); }

    // Segments and answers the clouds the slot receives until ROS shuts down.
    void Work() {
        while (ros::ok()) {
            sensor_msgs::PointCloud2ConstPtr cloud;
            Clock::time_point arrived;
            {
                std::unique_lock<std::mutex> lock(slot_lock_);
                slot_ready_.wait_for(lock, std::chrono::milliseconds(100),
                                     [this] { return slot_ != nullptr; });
                if (!slot_) continue;
                cloud = std::move(slot_);
                slot_ = nullptr;
                arrived = slot_arrival_;
            }
            const double queue_ms =
                std::chrono::duration<double, std::milli>(Clock::now() - arrived).count();
            try {
                const SceneResult result =
                    pipeline_.Process(LayoutOf(*cloud), cloud->data.data(), cloud->data.size(),
                                      Nanoseconds(cloud->header.stamp), cloud->header.frame_id);
                if (result.problem != CloudProblem::kNone) Report(*cloud, result);
                objects_.publish(ObjectsMessage(cloud->header, result, queue_ms));
                markers_.publish(Markers(cloud->header, result));
            } catch (const std::exception& error) {
                // Not the cloud's fault (the memory busy or unreadable): said in the answer's
                // status, logged at most every 10 s.
                ROS_ERROR_THROTTLE(10.0, "oe3d_ros: cloud stamped %u.%09u: %s",
                                   cloud->header.stamp.sec, cloud->header.stamp.nsec, error.what());
                SceneResult failed;
                failed.width = cloud->width;
                failed.height = cloud->height;
                failed.reason = error.what();
                objects_.publish(ObjectsMessage(cloud->header, failed, queue_ms));
            }
        }
    }

  private:
    void OnCloud(const sensor_msgs::PointCloud2ConstPtr& cloud) {
        std::lock_guard<std::mutex> guard(slot_lock_);
        if (slot_) {
            ++dropped_;
            ROS_DEBUG("oe3d_ros: dropped the cloud stamped %u.%09u for a newer one (%llu dropped)",
                      slot_->header.stamp.sec, slot_->header.stamp.nsec,
                      static_cast<unsigned long long>(dropped_));
        }
        slot_ = cloud;
        slot_arrival_ = Clock::now();
        slot_ready_.notify_one();
    }

    // Once per kind of problem at warning level, with the cloud and the reason.
    void Report(const sensor_msgs::PointCloud2& cloud, const SceneResult& result) {
        const std::string kind = ProblemName(result.problem);
        if (warned_.insert(result.problem).second) {
            ROS_WARN(
                "oe3d_ros: cloud on %s (frame '%s', stamp %u.%09u, %u x %u) not segmented: "
                "%s: %s (further clouds with this problem are logged at debug level)",
                cloud_topic_.c_str(), cloud.header.frame_id.c_str(), cloud.header.stamp.sec,
                cloud.header.stamp.nsec, cloud.width, cloud.height, kind.c_str(),
                result.reason.c_str());
        } else {
            ROS_DEBUG("oe3d_ros: cloud stamped %u.%09u not segmented: %s: %s",
                      cloud.header.stamp.sec, cloud.header.stamp.nsec, kind.c_str(),
                      result.reason.c_str());
        }
    }

    bool Label(oe3d_ros::LabelObject::Request& request, oe3d_ros::LabelObject::Response& response,
               bool correct) {
        LabelRequest label;
        label.stamp_ns = Nanoseconds(request.stamp);
        label.index = request.index;
        label.col = request.col;
        label.row = request.row;
        label.category = request.category;
        label.correct = correct;
        try {
            const LabelResult result = pipeline_.Label(label);
            response.success = true;
            response.index = static_cast<std::uint32_t>(result.index);
            response.stamp = StampOf(result.stamp_ns);
            response.created = result.created;
            response.instances = static_cast<std::uint32_t>(result.instances);
            ROS_INFO("oe3d_ros: %s object %d of the cloud stamped %u.%09u as '%s' (%d instances)",
                     correct ? "corrected" : "taught", result.index, response.stamp.sec,
                     response.stamp.nsec, label.category.c_str(), result.instances);
        } catch (const std::exception& error) {
            response.success = false;
            response.message = error.what();
        }
        return true;
    }
    bool OnTeach(oe3d_ros::LabelObject::Request& request,
                 oe3d_ros::LabelObject::Response& response) {
        return Label(request, response, false);
    }
    bool OnCorrect(oe3d_ros::LabelObject::Request& request,
                   oe3d_ros::LabelObject::Response& response) {
        return Label(request, response, true);
    }
    bool OnForget(oe3d_ros::Forget::Request& request, oe3d_ros::Forget::Response& response) {
        try {
            pipeline_.Forget(request.category);
            response.success = true;
        } catch (const std::exception& error) {
            response.success = false;
            response.message = error.what();
        }
        return true;
    }
    bool OnRename(oe3d_ros::Rename::Request& request, oe3d_ros::Rename::Response& response) {
        try {
            pipeline_.Rename(request.old_name, request.new_name);
            response.success = true;
        } catch (const std::exception& error) {
            response.success = false;
            response.message = error.what();
        }
        return true;
    }
    bool OnListCategories(oe3d_ros::ListCategories::Request&,
                          oe3d_ros::ListCategories::Response& response) {
        try {
            std::int64_t generation = 0;
            for (const CategoryEntry& entry : pipeline_.Categories(&generation)) {
                response.names.push_back(entry.name);
                response.instances.push_back(static_cast<std::uint32_t>(entry.instances));
            }
            response.generation = generation;
        } catch (const std::exception& error) {
            ROS_ERROR("oe3d_ros: list_categories: %s", error.what());
            return false;
        }
        return true;
    }
    bool OnGetObjectClouds(oe3d_ros::GetObjectClouds::Request& request,
                           oe3d_ros::GetObjectClouds::Response& response) {
        try {
            std::uint64_t stamp = Nanoseconds(request.stamp);
            std::string frame;
            const auto clouds = pipeline_.ObjectClouds(&stamp, request.indices, &frame);
            response.header.stamp = StampOf(stamp);
            response.header.frame_id = frame;
            for (const ObjectCloud& object : clouds) {
                response.clouds.push_back(ToMessage(object));
                response.clouds.back().header = response.header;
            }
            response.success = true;
        } catch (const std::exception& error) {
            response.success = false;
            response.message = error.what();
        }
        return true;
    }

    Pipeline& pipeline_;
    ros::Publisher objects_;
    ros::Publisher markers_;
    ros::Subscriber clouds_;
    std::vector<ros::ServiceServer> services_;
    std::string cloud_topic_;

    std::mutex slot_lock_;
    std::condition_variable slot_ready_;
    sensor_msgs::PointCloud2ConstPtr slot_;  // the newest cloud not yet taken
    Clock::time_point slot_arrival_;
    std::uint64_t dropped_ = 0;

    std::set<CloudProblem> warned_;  // worker thread only
};

}  // namespace
}  // namespace oe3d::ros_node

int main(int argc, char** argv) {
    using namespace oe3d::ros_node;
    if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
        std::printf(
            "oe3d_ros: segments organized XYZ + RGB clouds, recognizes their objects with an oe3d\n"
            "memory and learns from services (docs/ros.md).\n\n"
            "usage: oe3d_ros _memory:=FILE [_name:=value ...] [ROS remappings]\n\n"
            "parameters (private, ~name):\n");
        for (const ParamSpec& spec : ParamSpecs()) {
            std::printf("  %-20s %-7s %-34s %s\n", spec.name.c_str(),
                        ParamTypeName(spec.type).c_str(),
                        ("[" + ParamText(spec.default_value) + "]").c_str(), spec.help.c_str());
        }
        return 0;
    }
    ros::init(argc, argv, "oe3d_ros");
    ros::NodeHandle handle;
    ros::NodeHandle private_handle("~");
    Settings settings;
    try {
        settings = ReadSettings(private_handle);
    } catch (const std::exception& error) {
        ROS_FATAL("oe3d_ros: %s", error.what());
        return 2;
    }
    std::unique_ptr<Pipeline> pipeline;
    try {
        pipeline = std::make_unique<Pipeline>(settings);
    } catch (const std::exception& error) {
        ROS_FATAL("oe3d_ros: %s", error.what());
        return 1;
    }
    Node node(handle, private_handle, settings, *pipeline);
    // The subscription's callback and the services; the worker runs on its own thread.
    ros::AsyncSpinner spinner(2);
    spinner.start();
    std::int64_t generation = 0;
    const auto categories = pipeline->Categories(&generation);
    ROS_INFO("oe3d_ros: memory %s (%zu categories), segmenting %s, publishing %s and %s",
             settings.String("memory").c_str(), categories.size(), node.cloud_topic().c_str(),
             node.objects_topic().c_str(), node.markers_topic().c_str());
    std::thread worker([&node] { node.Work(); });
    ros::waitForShutdown();
    worker.join();
    return 0;
}
