// Keyword parameters: the names and text forms of learning::AgentParams::Fields()/Set(), used
// generically so that a field added to the library is a keyword of the module at once.
#include <algorithm>
#include <map>

#include "bindings.h"
#include "oe3d/core/error.h"
#include "oe3d/core/text.h"

namespace oe3d::python {
namespace {

// numpy scalars (and 0-d arrays) carry a dtype whose kind is b, i, u or f.
std::string NumpyKind(py::handle value) {
    if (!py::hasattr(value, "dtype") || !py::hasattr(value, "item")) return "";
    const py::object dtype = value.attr("dtype");
    if (!py::hasattr(dtype, "kind")) return "";
    return py::str(dtype.attr("kind")).cast<std::string>();
}

std::string Join(const std::vector<std::string>& names) {
    std::string text;
    for (const auto& name : names) text += (text.empty() ? "" : ", ") + name;
    return text;
}

}  // namespace

std::string ValueText(std::string_view name, py::handle handle) {
    const auto value = py::reinterpret_borrow<py::object>(handle);
    const std::string kind = NumpyKind(value);
    if (py::isinstance<py::bool_>(value) || kind == "b") {
        return value.cast<bool>() ? "true" : "false";
    }
    if (py::isinstance<py::int_>(value) || kind == "i" || kind == "u") {
        return py::str(py::int_(value)).cast<std::string>();
    }
    if (py::isinstance<py::float_>(value) || kind == "f") {
        return py::repr(py::float_(value)).cast<std::string>();  // shortest exact text
    }
    if (py::isinstance<py::str>(value)) return value.cast<std::string>();
    throw py::type_error(std::string(name) + ": expected a number, a bool or a str, got " +
                         py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>());
}

std::vector<std::string> AgentFieldNames() {
    std::vector<std::string> names;
    for (const auto& [name, value] : learning::AgentParams{}.Fields()) names.push_back(name);
    return names;
}

std::vector<std::string> FeatureFieldNames() {
    std::vector<std::string> names;
    for (const auto& [name, value] : features::FeatureParams{}.Fields()) names.push_back(name);
    names.push_back("threads");
    return names;
}

features::FeatureParams ApplyFeatureParams(const py::kwargs& kwargs, std::string_view function) {
    const auto allowed = FeatureFieldNames();
    std::map<std::string, std::string> given;  // field -> text
    for (const auto& [key, value] : kwargs) {
        const std::string name = py::str(key).cast<std::string>();
        if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
            throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" +
                                 name + "' (its parameters: " + Join(allowed) + ")");
        }
        given[name] = ValueText(name, value);
    }
    features::FeatureParams params;
    for (const auto& name : allowed) {
        const auto it = given.find(name);
        if (it == given.end()) continue;
        if (name == "threads") {
            params.threads = ParseNumber<int>("feature parameter threads", it->second);
        } else {
            params.Set(name, it->second);
        }
    }
    return params;
}

learning::AgentParams ApplyParams(learning::AgentParams base, const py::kwargs& kwargs,
                                  const std::vector<std::string>& allowed,
                                  std::string_view function,
                                  const std::vector<std::pair<std::string, std::string>>& renamed) {
    std::map<std::string, std::string> given;  // field -> text
    for (const auto& [key, value] : kwargs) {
        const std::string name = py::str(key).cast<std::string>();
        if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
            throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" +
                                 name + "' (its parameters: " + Join(allowed) + ")");
        }
        std::string field = name;
        for (const auto& [from, to] : renamed) {
            if (from == name) field = to;
        }
        given[field] = ValueText(name, value);
    }
    for (const auto& field : AgentFieldNames()) {
        const auto it = given.find(field);
        if (it != given.end()) base.Set(field, it->second);
    }
    return base;
}

py::dict FieldsDict(const std::vector<std::pair<std::string, std::string>>& fields) {
    py::dict dict;
    for (const auto& [name, value] : fields) dict[py::str(name)] = value;
    return dict;
}

std::string ParamsDoc(const std::vector<std::string>& names) {
    std::vector<std::pair<std::string, std::string>> defaults = learning::AgentParams{}.Fields();
    for (const auto& field : features::FeatureParams{}.Fields()) defaults.push_back(field);
    std::string doc;
    for (const auto& name : names) {
        for (const auto& [field, value] : defaults) {
            if (field == name) {
                doc += "    " + name + " = " + value + "\n";
                break;
            }
        }
    }
    return doc;
}

std::chrono::milliseconds Timeout(double seconds) {
    if (!(seconds >= 0.0) || seconds > 86400.0) {
        throw InvalidArgument("timeout: must be between 0 and 86400 seconds");
    }
    return std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000.0));
}

py::object JsonToPython(const nlohmann::json& value) {
    // Exactly what a caller reading the JSON file gets: the writer's text, read by json.loads.
    return py::module_::import("json").attr("loads")(value.dump());
}

}  // namespace oe3d::python
