// The node's parameters: one table of every ROS parameter of oe3d_ros (its name, type, default
// and meaning), which drives reading them from the parameter server, checking them and
// documenting them. The segmentation parameters and unknown_threshold are those of `oe3d scene
// recognize` (the option --max-plane-angle is the parameter max_plane_angle) with the same
// defaults (scene::SegmentationParams); threads and timeout are those of `oe3d serve`.
//
// This header is C++17 (the node's ROS translation units are built as C++17: Debian's ROS 1
// headers do not compile as C++20) and includes nothing of the library.
//
// Threading: ParamSpecs is immutable; a Settings is a plain value.
#pragma once

#include <map>
#include <string>
#include <variant>
#include <vector>

namespace oe3d::ros_node {

enum class ParamType { kBool, kInt, kDouble, kString };

using ParamValue = std::variant<bool, int, double, std::string>;

struct ParamSpec {
    std::string name;        // the ROS parameter, private to the node (~name)
    std::string cli_option;  // the option of `oe3d scene recognize` or `oe3d serve`; "" if none
    ParamType type = ParamType::kString;
    ParamValue default_value;
    std::string help;
};

// Every parameter, in the order the documentation lists them.
const std::vector<ParamSpec>& ParamSpecs();

// "bool", "int", "double" or "string".
std::string ParamTypeName(ParamType type);
// A value as a person writes it: true, 300, 0.0075, convex.
std::string ParamText(const ParamValue& value);

class Settings {
  public:
    Settings();  // every default

    // Sets one parameter. Throws oe3d::InvalidArgument naming it when the name is unknown or
    // the value's type is not the parameter's (an int is taken for a double).
    void Set(const std::string& name, const ParamValue& value);

    bool Bool(const std::string& name) const;
    int Int(const std::string& name) const;
    double Double(const std::string& name) const;
    const std::string& String(const std::string& name) const;

    // Checks every value as the library checks it (scene::SegmentationParams::Validate and the
    // node's own ranges); throws oe3d::InvalidArgument with one line naming the parameter.
    void Validate() const;

  private:
    const ParamValue& Get(const std::string& name, ParamType type) const;
    std::map<std::string, ParamValue> values_;
};

}  // namespace oe3d::ros_node
