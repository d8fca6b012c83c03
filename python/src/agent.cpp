// oe3d.Agent (learning::Agent) and oe3d.Recognition (learning::Recognition).
#include <algorithm>

#include "bindings.h"
#include "oe3d/core/error.h"
#include "oe3d/representation/method.h"

namespace oe3d::python {
namespace {

using namespace pybind11::literals;

py::list Ranking(const learning::Recognition& recognition) {
    py::list ranking;
    for (const auto& score : recognition.ranking) {
        ranking.append(py::make_tuple(score.category, score.distance));
    }
    return ranking;
}

// The command line's --json form of a recognition (oe3d recognize --json, one result).
py::dict RecognitionDict(const learning::Recognition& recognition) {
    py::list ranking;
    for (const auto& score : recognition.ranking) {
        ranking.append(py::dict("category"_a = score.category, "distance"_a = score.distance));
    }
    return py::dict("category"_a = recognition.category, "distance"_a = recognition.distance,
                    "ranking"_a = ranking);
}

std::vector<std::string> Without(std::vector<std::string> names, const std::string& name) {
    names.erase(std::remove(names.begin(), names.end(), name), names.end());
    return names;
}

}  // namespace

void BindAgent(py::module_& m) {
    py::class_<learning::Recognition>(m, "Recognition", R"doc(
An answer (learning::Recognition): category ("unknown" when nothing is known or the answer is
rejected), distance (the object-category distance of the answer) and ranking (every known
category as (name, distance), nearest first).
)doc")
        .def_readonly("category", &learning::Recognition::category,
                      "The answer: a category name, or \"unknown\".")
        .def_readonly("distance", &learning::Recognition::distance,
                      "The object-category distance of the answer (of the nearest category when "
                      "the answer is unknown).")
        .def_property_readonly("ranking", &Ranking,
                               "Every known category as (name, distance), nearest first.")
        .def("to_dict", &RecognitionDict,
             "The answer as `oe3d recognize --json` prints it: {category, distance, ranking: "
             "[{category, distance}, ...]}.")
        .def("__repr__", [](const learning::Recognition& recognition) {
            return "oe3d.Recognition(category=" +
                   py::repr(py::str(recognition.category)).cast<std::string>() +
                   ", distance=" + py::repr(py::float_(recognition.distance)).cast<std::string>() +
                   ")";
        });

    const auto names = Without(AgentFieldNames(), "method");
    const std::string agent_doc = R"doc(
The open-ended learning agent (learning::Agent): instance-based learning and recognition over
one of the methods (oe3d.methods(): bow, lda, local-lda, generic, hybrid, race).

Agent(method="hybrid", pool=None, **params)

pool: the views the shared dictionary is learned from (every method but race needs one): a
dataset folder or list file (as `oe3d init --pool`), a sequence of views, or an
(M, bins) float array of spin images. A view is an oe3d.Features, an oe3d.Cloud, an (N, 3)
xyz array, an open3d.geometry.PointCloud or a .pcd/.ply path; the agent describes clouds and
files with its own feature parameters.

Keyword parameters, the library's names (learning::AgentParams::Fields) and defaults (the
paper's); any other keyword is a TypeError, a bad value oe3d.InvalidArgument:

)doc" + ParamsDoc(names) + R"doc(
Threading: the GIL is released while the agent computes. recognize may run on many threads
at once; teach, correct, update_topics, forget and rename take the agent's exclusive lock.
)doc";

    py::class_<learning::Agent>(m, "Agent", agent_doc.c_str())
        .def(py::init([names](const std::string& method, py::handle pool, py::kwargs kwargs) {
                 learning::AgentParams params;
                 params.Set("method", method);
                 params = ApplyParams(params, kwargs, names, "Agent");
                 params.Validate();
                 const PendingPool pending = InspectPool(pool);
                 py::gil_scoped_release release;
                 const FeatureMatrix spin_images =
                     RealizePool(pending, params.features, params.method.threads);
                 return learning::Agent(params, spin_images);
             }),
             "method"_a = learning::AgentParams{}.method.method, "pool"_a = py::none())
        .def(
            "teach",
            [](learning::Agent& agent, const std::string& category, py::handle views) {
                const PendingViews pending = InspectViews(views);
                py::gil_scoped_release release;
                const auto described =
                    RealizeAll(pending, agent.params().Extraction(), agent.params().method.threads);
                agent.Teach(category, described);
            },
            "category"_a, "views"_a,
            R"doc(Teaches one view or a sequence of views as instances of `category`, creating
it when new.)doc")
        .def(
            "recognize",
            [](const learning::Agent& agent, py::handle view) {
                PendingViews keep;
                const PendingView one = InspectView(view, keep);
                py::gil_scoped_release release;
                if (one.ready) return agent.Recognize(*one.ready);
                return agent.Recognize(Realize(one, agent.params().Extraction()));
            },
            "view"_a, "The agent's answer for one view, as an oe3d.Recognition.")
        .def(
            "correct",
            [](learning::Agent& agent, py::handle view, const std::string& category) {
                PendingViews keep;
                const PendingView one = InspectView(view, keep);
                py::gil_scoped_release release;
                if (one.ready) return agent.Correct(*one.ready, category);
                agent.Correct(Realize(one, agent.params().Extraction()), category);
            },
            "view"_a, "category"_a,
            "The teacher's correction: `view` is an instance of `category` (stored as one).")
        .def(
            "features",
            [](const learning::Agent& agent, py::handle view) {
                PendingViews keep;
                const PendingView one = InspectView(view, keep);
                py::gil_scoped_release release;
                return Realize(one, agent.params().Extraction());
            },
            "view"_a, "The view's oe3d.Features with the agent's feature parameters.")
        .def("update_topics", &learning::Agent::UpdateTopics,
             py::call_guard<py::gil_scoped_release>(),
             "Re-learns the shared topics from every stored instance (methods without topics: "
             "nothing).")
        .def("forget", &learning::Agent::Forget, "category"_a,
             py::call_guard<py::gil_scoped_release>(), "Removes a category and its instances.")
        .def("rename", &learning::Agent::Rename, "old_name"_a, "new_name"_a,
             py::call_guard<py::gil_scoped_release>(), "Renames a category.")
        .def("categories", &learning::Agent::Categories,
             "The known categories' names, in the agent's order.")
        .def("instance_count", &learning::Agent::InstanceCount, "category"_a,
             "The stored instances of one category.")
        .def_property_readonly("total_instances", &learning::Agent::TotalInstances,
                               "The stored instances of every category.")
        .def_property_readonly(
            "method", [](const learning::Agent& agent) { return agent.params().method.method; },
            "The method's name.")
        .def_property_readonly(
            "params",
            [](const learning::Agent& agent) { return FieldsDict(agent.params().Fields()); },
            "Every parameter as {name: text}, the form memories and result files record.")
        .def("__repr__", [](const learning::Agent& agent) {
            return "oe3d.Agent(method='" + agent.params().method.method + "', " +
                   std::to_string(agent.Categories().size()) + " categories, " +
                   std::to_string(agent.TotalInstances()) + " instances)";
        });

    m.def(
        "default_params", [] { return FieldsDict(learning::AgentParams{}.Fields()); },
        "Every agent parameter with its default, as {name: text} (learning::AgentParams).");
    m.def("methods", &representation::MethodNames, "The names of every method.");
}

}  // namespace oe3d::python
