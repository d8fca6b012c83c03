// oe3d.Memory (memory::Memory): the perceptual memory file, shared with the command line.
#include <algorithm>
#include <memory>
#include <mutex>

#include "bindings.h"
#include "oe3d/core/error.h"
#include "oe3d/memory/memory.h"

namespace oe3d::python {
namespace {

using namespace pybind11::literals;

const double kDefaultSeconds = std::chrono::duration<double>(memory::kDefaultTimeout).count();

// A memory is one connection, to be used from one thread at a time: the lock serialises the
// calls of Python threads sharing one object (each takes it with the GIL released).
struct PyMemory {
    std::optional<memory::Memory> memory;
    std::mutex lock;
};

template <typename F>
auto Locked(PyMemory& self, F&& body) {
    std::lock_guard guard(self.lock);
    if (!self.memory) throw py::value_error("the memory is closed");
    return body(*self.memory);
}

memory::Mode ParseMode(const std::string& mode) {
    if (mode == "r" || mode == "read") return memory::Mode::kRead;
    if (mode == "w" || mode == "write") return memory::Mode::kWrite;
    throw InvalidArgument("mode: '" + mode + "' is not r (read) or w (write)");
}

// The command line's --json form of a teach or correct (oe3d teach --json).
py::dict TeachDict(const memory::TeachResult& result) {
    return py::dict("category"_a = result.category, "created"_a = result.created,
                    "category_instances"_a = result.category_instances,
                    "instance_ids"_a = result.instance_ids);
}

std::vector<std::string> Sources(const PendingViews& pending, py::handle sources) {
    std::vector<std::string> given;
    if (sources.is_none()) {
        for (const auto& view : pending.views) given.push_back(view.source);
        // The library takes no sources, or one per view.
        if (std::all_of(given.begin(), given.end(), [](const auto& s) { return s.empty(); })) {
            given.clear();
        }
        return given;
    }
    for (const py::handle source : sources) given.push_back(py::str(source).cast<std::string>());
    return given;
}

std::unique_ptr<PyMemory> Open(py::handle path, const std::string& mode, double timeout) {
    const std::filesystem::path file = ToPath(path);
    const memory::Mode parsed = ParseMode(mode);
    const auto wait = Timeout(timeout);
    py::gil_scoped_release release;
    auto memory = std::make_unique<PyMemory>();
    memory->memory = memory::Memory::Open(file, parsed, wait);
    return memory;
}

}  // namespace

void BindMemory(py::module_& m) {
    const auto names = AgentFieldNames();
    const std::string create_doc = R"doc(
Creates a new memory file (as `oe3d init`) with a new agent: `method`, `pool` and the keyword
parameters as for oe3d.Agent. A pool given as a folder or list file is recorded as the memory's
pool. An existing file is never overwritten (oe3d.InvalidInput). The memory is open for writing.
Parameters and defaults:

)doc" + ParamsDoc(names);

    py::class_<PyMemory>(m, "Memory", R"doc(
A perceptual memory (memory::Memory): an agent kept in one SQLite file, shared with the
command line and other processes (`oe3d teach`, `oe3d recognize` read and write the same
files). Every change is one transaction; recognition uses the latest committed state.

Memory(path, mode="r", *, timeout=10.0) opens an existing memory (as Memory.open); mode "r"
reads only, "w" may change it. A missing file is oe3d.IoError, a file that is not a memory (or
is corrupt, or of a newer schema) oe3d.FormatError, the write lock not obtained within `timeout`
seconds oe3d.BusyError (a TimeoutError). Use it as a context manager to close it.

Threading: the GIL is released during every call; calls on one Memory from several threads
run one at a time (give each thread its own Memory to run them at once).
)doc")
        .def(py::init(&Open), "path"_a, "mode"_a = "r", py::kw_only(),
             "timeout"_a = kDefaultSeconds)
        .def_static("open", &Open, "path"_a, "mode"_a = "r", py::kw_only(),
                    "timeout"_a = kDefaultSeconds,
                    "Opens an existing memory: the same as Memory(path, mode, timeout=...).")
        .def_static(
            "create",
            [names](py::handle path, const std::string& method, py::handle pool, double timeout,
                    py::kwargs kwargs) {
                const std::filesystem::path file = ToPath(path);
                learning::AgentParams params;
                params.Set("method", method);
                std::vector<std::string> allowed = names;
                allowed.erase(std::remove(allowed.begin(), allowed.end(), "method"), allowed.end());
                params = ApplyParams(params, kwargs, allowed, "Memory.create");
                params.Validate();
                const auto wait = Timeout(timeout);
                const PendingPool pending = InspectPool(pool);
                py::gil_scoped_release release;
                if (std::filesystem::exists(file)) {
                    throw InvalidInput(file.string() +
                                       ": already exists; refusing to overwrite it");
                }
                const FeatureMatrix spin_images =
                    RealizePool(pending, params.features, params.method.threads);
                auto created = std::make_unique<PyMemory>();
                created->memory =
                    memory::Memory::Create(file, params, spin_images,
                                           pending.source ? pending.source->string() : "", wait);
                return created;
            },
            "path"_a, "method"_a = learning::AgentParams{}.method.method, "pool"_a = py::none(),
            py::kw_only(), "timeout"_a = kDefaultSeconds, create_doc.c_str())
        .def(
            "teach",
            [](PyMemory& self, const std::string& category, py::handle views, py::handle sources) {
                const PendingViews pending = InspectViews(views);
                const auto given = Sources(pending, sources);
                py::gil_scoped_release release;
                const auto result = Locked(self, [&](memory::Memory& memory) {
                    const auto& params = memory.params();
                    const auto described =
                        RealizeAll(pending, params.Extraction(), params.method.threads);
                    return memory.Teach(category, described, given);
                });
                py::gil_scoped_acquire acquire;
                return TeachDict(result);
            },
            "category"_a, "views"_a, "sources"_a = py::none(),
            R"doc(Teaches one view or a sequence of views as instances of `category` (created
when new), in one transaction. `sources` names where each view came from (default: the path of
each view given as a path). Returns {category, created, category_instances, instance_ids}, as
`oe3d teach --json`.)doc")
        .def(
            "recognize",
            [](PyMemory& self, py::handle view) {
                PendingViews keep;
                const PendingView one = InspectView(view, keep);
                py::gil_scoped_release release;
                return Locked(self, [&](memory::Memory& memory) {
                    if (one.ready) return memory.Recognize(*one.ready);
                    return memory.Recognize(Realize(one, memory.params().Extraction()));
                });
            },
            "view"_a,
            "The answer for one view with the latest committed state, as an oe3d.Recognition.")
        .def(
            "correct",
            [](PyMemory& self, py::handle view, const std::string& category, py::handle source) {
                PendingViews keep;
                const PendingView one = InspectView(view, keep);
                const std::string given =
                    source.is_none() ? one.source : py::str(source).cast<std::string>();
                py::gil_scoped_release release;
                const auto result = Locked(self, [&](memory::Memory& memory) {
                    if (one.ready) return memory.Correct(*one.ready, category, given);
                    return memory.Correct(Realize(one, memory.params().Extraction()), category,
                                          given);
                });
                py::gil_scoped_acquire acquire;
                return TeachDict(result);
            },
            "view"_a, "category"_a, "source"_a = py::none(),
            R"doc(The teacher's correction: `view` is an instance of `category` (stored as one).
Returns the same dictionary as teach.)doc")
        .def(
            "forget",
            [](PyMemory& self, const std::string& category) {
                py::gil_scoped_release release;
                Locked(self, [&](memory::Memory& memory) { memory.Forget(category); });
            },
            "category"_a, "Removes a category and its instances (unknown: oe3d.InvalidInput).")
        .def(
            "rename",
            [](PyMemory& self, const std::string& old_name, const std::string& new_name) {
                py::gil_scoped_release release;
                Locked(self, [&](memory::Memory& memory) { memory.Rename(old_name, new_name); });
            },
            "old_name"_a, "new_name"_a, "Renames a category.")
        .def(
            "update_topics",
            [](PyMemory& self) {
                py::gil_scoped_release release;
                Locked(self, [&](memory::Memory& memory) { memory.UpdateTopics(); });
            },
            "Re-learns the shared topics from every stored instance.")
        .def(
            "categories",
            [](PyMemory& self) {
                py::gil_scoped_release release;
                return Locked(self, [&](memory::Memory& memory) {
                    std::vector<std::string> known;
                    for (const auto& category : memory.Categories()) known.push_back(category.name);
                    return known;
                });
            },
            "The known categories' names, in the agent's order (read from the file's tables).")
        .def(
            "instance_count",
            [](PyMemory& self, const std::string& category) {
                py::gil_scoped_release release;
                return Locked(self, [&](memory::Memory& memory) {
                    for (const auto& info : memory.Categories()) {
                        if (info.name == category) return info.instances;
                    }
                    throw InvalidInput(memory.path().string() + ": no category '" + category + "'");
                });
            },
            "category"_a, "The stored instances of one category.")
        .def(
            "instances",
            [](PyMemory& self, const std::string& category) {
                std::vector<memory::InstanceInfo> instances;
                {
                    py::gil_scoped_release release;
                    instances = Locked(
                        self, [&](memory::Memory& memory) { return memory.Instances(category); });
                }
                py::list list;
                for (const auto& instance : instances) {
                    list.append(py::dict("id"_a = instance.id, "category"_a = instance.category,
                                         "ordinal"_a = instance.ordinal,
                                         "source"_a = instance.source, "taught"_a = instance.taught,
                                         "keypoints"_a = instance.keypoints));
                }
                return list;
            },
            "category"_a = "",
            R"doc(Every stored instance (of `category` only, unless empty) as {id, category,
ordinal, source, taught, keypoints}, as `oe3d instances --json`.)doc")
        .def(
            "info",
            [](PyMemory& self) {
                memory::MemoryInfo info;
                {
                    py::gil_scoped_release release;
                    info = Locked(self, [&](memory::Memory& memory) { return memory.Info(); });
                }
                return py::dict(
                    "memory"_a = info.path.string(), "schema_version"_a = info.schema_version,
                    "method"_a = info.method, "params"_a = FieldsDict(info.params),
                    "categories"_a = info.categories, "instances"_a = info.instances,
                    "file_bytes"_a = info.file_bytes, "state_bytes"_a = info.state_bytes,
                    "caches_bytes"_a = info.caches_bytes, "instance_bytes"_a = info.instance_bytes,
                    "generation"_a = info.generation, "created"_a = info.created,
                    "modified"_a = info.modified, "pool"_a = info.pool);
            },
            "The method, every parameter, sizes and times, as `oe3d info --json`.")
        .def(
            "refresh",
            [](PyMemory& self) {
                py::gil_scoped_release release;
                return Locked(self, [&](memory::Memory& memory) { return memory.Refresh(); });
            },
            "Re-reads the state if another process committed since; True when it did.")
        .def_property_readonly(
            "params",
            [](PyMemory& self) {
                return FieldsDict(
                    Locked(self, [&](memory::Memory& memory) { return memory.params().Fields(); }));
            },
            "The parameters the memory was created with, as {name: text}.")
        .def_property_readonly(
            "path",
            [](PyMemory& self) {
                return Locked(self, [&](memory::Memory& memory) { return memory.path().string(); });
            },
            "The memory file's path.")
        .def_property_readonly(
            "mode",
            [](PyMemory& self) {
                return Locked(self, [&](memory::Memory& memory) {
                    return std::string(memory.mode() == memory::Mode::kRead ? "r" : "w");
                });
            },
            "\"r\" or \"w\".")
        .def_property_readonly(
            "closed", [](PyMemory& self) { return !self.memory.has_value(); },
            "True after close().")
        .def(
            "close",
            [](PyMemory& self) {
                py::gil_scoped_release release;
                std::lock_guard guard(self.lock);
                self.memory.reset();
            },
            "Closes the file (every change is already on disk); later calls raise ValueError.")
        .def(
            "__enter__", [](py::object self) { return self; }, "Returns the memory itself.")
        .def(
            "__exit__",
            [](PyMemory& self, py::handle, py::handle, py::handle) {
                py::gil_scoped_release release;
                std::lock_guard guard(self.lock);
                self.memory.reset();
            },
            "Closes the memory.")
        .def("__repr__", [](PyMemory& self) {
            if (!self.memory) return std::string("oe3d.Memory(closed)");
            return "oe3d.Memory('" + self.memory->path().string() + "', mode='" +
                   (self.memory->mode() == memory::Mode::kRead ? "r" : "w") + "')";
        });
}

}  // namespace oe3d::python
