#include "oe3d/memory/memory.h"

#include <algorithm>
#include <future>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "oe3d/core/bytes.h"
#include "oe3d/core/error.h"
#include "oe3d/features/esf.h"
#include "store.h"

namespace oe3d::memory {
namespace {

constexpr const char* kInstanceTag = "OEIV";
// Version 1: keypoints, spin images, colour. Version 2 adds the ESF histogram; version 3 the
// radius (ViewFeatures::radius) after the ESF histogram, which may then be empty. A view is
// written in the oldest version that holds it, so the bytes of a view without a radius are
// what they always were.
constexpr std::uint32_t kInstanceVersion = 3;

std::vector<std::uint8_t> EncodeView(const features::ViewFeatures& view) {
    ByteWriter out;
    const std::uint32_t version = features::RadiusMeasured(view.radius) ? 3
                                  : view.esf.size() > 0                 ? 2
                                                                        : 1;
    out.Header(kInstanceTag, version);
    out.PutMatrix(view.keypoints);
    out.PutMatrix(view.spin_images);
    out.PutVector(view.colour);
    if (version >= 2) out.PutVector(view.esf);
    if (version >= 3) out.Put<float>(view.radius);
    return out.Release();
}

features::ViewFeatures DecodeView(std::span<const std::uint8_t> bytes, const std::string& what,
                                  int bins) {
    ByteReader in(bytes, what);
    const std::uint32_t version = in.ExpectHeader(kInstanceTag, kInstanceVersion);
    features::ViewFeatures view;
    view.keypoints = in.GetMatrix();
    view.spin_images = in.GetMatrix();
    view.colour = in.GetVector();
    if (version >= 2) view.esf = in.GetVector();  // version 1: no ESF (empty)
    if (version >= 3) {
        view.radius = in.Get<float>();
        if (!features::RadiusMeasured(view.radius)) in.Fail("a radius not > 0");
    }
    in.ExpectEnd();
    if (view.spin_images.cols() != bins || view.spin_images.rows() == 0 ||
        (view.keypoints.rows() != 0 && view.keypoints.rows() != view.spin_images.rows())) {
        in.Fail("spin images of the wrong shape");
    }
    if (version == 2 && view.esf.size() == 0) in.Fail("a version 2 view without its ESF");
    return view;
}

void ValidateCategoryName(const std::string& name) {
    if (name.empty()) throw InvalidArgument("category name: must not be empty");
    if (name.size() > 200) throw InvalidArgument("category name: longer than 200 bytes");
    if (name == learning::kUnknown) {
        throw InvalidArgument("category name: '" + name + "' is reserved for rejected answers");
    }
    for (const unsigned char c : name) {
        if (c < 0x20 || c == 0x7f) {
            throw InvalidArgument("category name: must not contain control characters");
        }
    }
}

// The number of keypoints of an encoded view, from the first bytes of its blob (EncodeView's
// layout: header, keypoints matrix, spin images matrix).
int KeypointCount(std::span<const std::uint8_t> prefix, const std::string& what) {
    ByteReader in(prefix, what);
    in.ExpectHeader(kInstanceTag, kInstanceVersion);
    auto keypoints = in.Get<std::uint64_t>();
    in.Get<std::uint64_t>();  // columns
    // No keypoint positions stored (nor their bytes): the spin images' rows follow.
    if (keypoints == 0) keypoints = in.Get<std::uint64_t>();
    if (keypoints > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
        in.Fail("implausible number of keypoints");
    }
    return static_cast<int>(keypoints);
}

int TimeoutMs(std::chrono::milliseconds timeout) {
    if (timeout.count() < 0) throw InvalidArgument("timeout: must not be negative");
    return static_cast<int>(std::min<std::int64_t>(timeout.count(), 24 * 3600 * 1000));
}

}  // namespace

struct Memory::State {
    detail::Store store;
    Mode mode = Mode::kRead;
    learning::AgentParams params;
    std::optional<learning::Agent> agent;
    std::int64_t loaded_generation = -1;
    // The bytes of its own that the last save of the state and of the caches wrote (what a
    // change reserves for its new contents: the rest it holds where the contents lie).
    std::size_t state_bytes = 0;
    std::size_t caches_bytes = 0;
    // A content of loaded_generation as the file holds it, in the pieces it was read or written
    // in, and what keeps them alive. A change hands them to the store, which reuses the chunks
    // of what did not change (ByteWriter::PutShared pieces found within them).
    struct KnownContent {
        std::vector<std::span<const std::uint8_t>> pieces;
        std::shared_ptr<const void> keep;

        KnownContent() = default;
        explicit KnownContent(std::shared_ptr<const detail::Content> read)
            : pieces{std::span<const std::uint8_t>(*read)}, keep(std::move(read)) {}
        explicit KnownContent(std::shared_ptr<const ByteWriter> written)
            : pieces(written->Pieces()), keep(std::move(written)) {}
    };
    KnownContent state_content{};
    KnownContent caches_content{};
    int threads = kEveryCore;  // Memory::SetThreads

    std::string Name() const { return store.path().string(); }

    // Inside a transaction: (re)loads the agent unless it is already the committed one; with
    // `need_features` also the instances' spin images (every change needs them; recognition,
    // but for race, does not). Every blob is checked (checksum, shape) before it is used.
    // Returns true when it (re)read the state.
    bool EnsureCurrent(bool need_features) {
        const std::int64_t generation = store.Generation();
        if (agent && generation == loaded_generation) {
            if (need_features && !agent->HasFeatures()) {
                agent->AttachFeatures(ReadViews(store.Categories()));
            }
            return false;
        }
        agent.reset();
        loaded_generation = -1;
        state_content = KnownContent();
        caches_content = KnownContent();
        const auto categories = store.Categories();
        std::vector<int> counts;
        for (const auto& category : categories) counts.push_back(category.instances);
        // Shared with the agent, which keeps views of the parts it decodes only when needed
        // (SharedBytes: the colour histograms with the channel off, the shared words, the
        // stored representations).
        // Two cores share the work: the second tests the state's checksum and reads the caches
        // while the first decodes the state; then the second tests the caches' checksum while
        // the first decodes them (PendingCheck). The agent is used only after both tests
        // passed, and a failed test is the error even when decoding failed first (it explains
        // why).
        detail::PendingCheck state_check;
        detail::PendingCheck caches_check;
        const auto state_blob = std::make_shared<const detail::Content>(store.State(&state_check));
        // Before the first save, a guess of its own bytes: most of a content is held, not copied.
        state_bytes = state_blob->size() / 8;
        std::shared_ptr<const detail::Content> caches_kept;
        std::optional<ByteReader> caches_in;
        std::future<void> caches_tested;
        // The store is used by one thread at a time: by the second until it has read the
        // caches (caches_read is ready), by this one after that.
        std::promise<std::optional<detail::Content>> caches_promise;
        std::future<std::optional<detail::Content>> caches_read = caches_promise.get_future();
        std::future<void> state_tested = std::async(std::launch::async, [&] {
            try {
                caches_promise.set_value(store.Caches(generation, &caches_check));
            } catch (...) {
                caches_promise.set_exception(std::current_exception());
            }
            state_check.Run(*state_blob);
        });
        const auto tested = [&] {
            state_tested.get();
            if (caches_tested.valid()) caches_tested.get();
        };
        struct NoCaches {};  // race, or a version 1 file: the agent recomputes from the features
        const auto caches = [&]() -> ByteReader& {
            if (caches_in) return *caches_in;
            auto read = caches_read.get();
            if (!read) throw NoCaches{};
            caches_kept = std::make_shared<const detail::Content>(std::move(*read));
            caches_bytes = caches_kept->size() / 8;
            caches_tested = std::async(std::launch::async, [&] { caches_check.Run(*caches_kept); });
            return caches_in.emplace(*caches_kept, Name() + ": agent caches", caches_kept);
        };
        std::optional<learning::Agent> loaded;
        try {
            try {
                ByteReader in(*state_blob, Name() + ": agent state", state_blob);
                loaded = learning::Agent::LoadWithoutFeatures(in, caches, counts);
                if (loaded) {
                    in.ExpectEnd();
                    caches().ExpectEnd();
                    if (need_features && !loaded->HasFeatures()) {
                        loaded->AttachFeatures(ReadViews(categories));
                    }
                }
            } catch (const NoCaches&) {
                loaded.reset();
            }
            if (!loaded) {  // race, or a version 1 file: the agent recomputes from the spin images
                if (caches_read.valid()) caches_read.wait();  // the store is this thread's again
                ByteReader in(*state_blob, Name() + ": agent state", state_blob);
                loaded.emplace(learning::Agent::Load(in, ReadViews(categories)));
                in.ExpectEnd();
            }
        } catch (...) {
            tested();
            throw;
        }
        tested();
        const auto names = loaded->Categories();
        bool consistent = names.size() == categories.size();
        for (std::size_t c = 0; consistent && c < names.size(); ++c) {
            consistent = names[c] == categories[c].name &&
                         loaded->InstanceCount(names[c]) == categories[c].instances;
        }
        if (!consistent) {
            throw FormatError(Name() +
                              ": corrupted memory file: agent state disagrees with the "
                              "category table");
        }
        agent.emplace(std::move(*loaded));
        agent->SetThreads(threads);
        loaded_generation = generation;
        state_content = KnownContent(state_blob);
        if (caches_kept) caches_content = KnownContent(caches_kept);
        return true;
    }

    // Every instance's features, checksums and shapes checked, by category.
    std::vector<std::vector<features::ViewFeatures>> ReadViews(
        const std::vector<detail::StoredCategory>& categories) {
        std::vector<std::vector<features::ViewFeatures>> views(categories.size());
        for (std::size_t c = 0; c < categories.size(); ++c) views[c] = ReadViews(categories[c]);
        return views;
    }
    std::vector<features::ViewFeatures> ReadViews(const detail::StoredCategory& category) {
        std::vector<features::ViewFeatures> views;
        const int bins = params.features.Bins();
        store.VisitFeatures(category.id, [&](std::int64_t id, auto features) {
            views.push_back(
                DecodeView(features, Name() + ": instance " + std::to_string(id), bins));
        });
        return views;
    }

    // Inside a write transaction, the agent current: attaches the features of the categories
    // teaching `category` reads (and only those: the other instances are not read).
    void AttachForTeach(const std::string& category) {
        const auto needed = agent->FeaturesNeededToTeach(category);
        std::optional<std::vector<detail::StoredCategory>> rows;
        for (const int c : needed) {
            if (agent->HasFeatures(c)) continue;
            if (!rows) rows = store.Categories();
            auto views = ReadViews(rows->at(static_cast<std::size_t>(c)));
            if (static_cast<int>(views.size()) != rows->at(c).instances) {
                throw FormatError(Name() + ": corrupted memory file: category " + rows->at(c).name +
                                  " disagrees with its instances");
            }
            agent->AttachFeatures(c, std::move(views));
        }
    }

    // Records the agent's category order in the table (new categories get rows).
    void SyncCategories() {
        const auto rows = store.Categories(/*with_counts=*/false);
        std::unordered_map<std::string, const detail::StoredCategory*> by_name;
        for (const auto& row : rows) by_name[row.name] = &row;
        const auto names = agent->Categories();
        if (names.size() < rows.size()) {
            throw std::logic_error("memory: agent lost a category the table still holds");
        }
        for (std::size_t i = 0; i < names.size(); ++i) {
            const auto found = by_name.find(names[i]);
            if (found == by_name.end()) {
                store.AddCategory(names[i], static_cast<int>(i));
            } else if (found->second->position != static_cast<int>(i)) {
                store.SetCategoryPosition(found->second->id, static_cast<int>(i));
            }
        }
    }

    int Position(const std::string& category) const {
        const auto names = agent->Categories();
        const auto it = std::find(names.begin(), names.end(), category);
        if (it == names.end()) throw std::logic_error("memory: category missing from the agent");
        return static_cast<int>(it - names.begin());
    }

    // One transaction: lock, re-read if stale, `change` the agent and the tables, save, commit.
    // `all_features`: the change reads every instance's features (else `change` attaches what
    // it needs, AttachForTeach).
    void RequireWrite() const {
        if (mode != Mode::kWrite) {
            throw InvalidArgument(Name() + ": memory opened read-only; open it for writing");
        }
    }

    template <typename Change>
    void Mutate(bool all_features, Change&& change) {
        RequireWrite();
        store.BeginWrite();
        try {
            EnsureCurrent(all_features);
            store.UpgradeSchema();
            change();
            // The contents are written as the pieces the saves made: what the agent holds where
            // the loaded contents have it is neither copied nor hashed again.
            auto out = std::make_shared<ByteWriter>();
            out->Reserve(state_bytes + state_bytes / 8 + 4096);
            agent->Save(*out);
            store.SetState(out->Pieces(), state_content.pieces);
            state_bytes = out->OwnSize();
            auto caches = std::make_shared<ByteWriter>();
            caches->Reserve(caches_bytes + caches_bytes / 8 + 4096);
            agent->SaveCaches(*caches);
            caches_bytes = caches->OwnSize();
            const std::int64_t generation = store.BumpGeneration();
            // The caches row's previous content is that of loaded_generation only (a version 1
            // or 2 file's caches, or stale ones, are not what the chunks hold: no reuse).
            store.SetCaches(generation, caches->Pieces(), caches_content.pieces);
            try {
                store.Commit();
            } catch (const IoError& failure) {
                // A failure past the commit point leaves the change in the file: reported as a
                // failure, a caller would make it twice (a teach retried stores the view again).
                const std::optional<bool> committed = store.CommittedAfterAll(generation);
                if (!committed) {
                    throw IoError(std::string(failure.what()) +
                                  " (whether the change reached the file could not be read back)");
                }
                if (!*committed) throw;
            }
            loaded_generation = generation;
            state_content = KnownContent(std::shared_ptr<const ByteWriter>(std::move(out)));
            caches_content = KnownContent(std::shared_ptr<const ByteWriter>(std::move(caches)));
        } catch (...) {
            store.Rollback();
            // The agent may hold the change that was not committed: read it again next time.
            agent.reset();
            loaded_generation = -1;
            state_content = KnownContent();
            caches_content = KnownContent();
            throw;
        }
    }

    // One read transaction. A writer that died mid-commit since this memory was opened leaves
    // a hot journal, which a read-only connection cannot roll back (its first read fails, before
    // `query` has read anything): it is rolled back and the query run again.
    template <typename Query>
    auto Read(Query&& query) {
        for (int attempt = 1;; ++attempt) {
            store.BeginRead();
            try {
                auto result = query();
                store.Commit();
                return result;
            } catch (const detail::HotJournal&) {
                store.Rollback();
                if (attempt == 10) throw;  // writers dying again and again
                store.RollBackHotJournal();
            } catch (...) {
                store.Rollback();
                throw;
            }
        }
    }

    // Writes the instance rows of views just added to `category` by the agent.
    TeachResult AddRows(const std::string& category, int old_count,
                        std::span<const features::ViewFeatures> views,
                        std::span<const std::string> sources, bool created) {
        SyncCategories();
        const auto row = store.FindCategory(category);
        if (!row) throw std::logic_error("memory: category row missing after sync");
        const int position = Position(category);
        TeachResult result;
        result.category = category;
        result.created = created;
        result.category_instances = agent->InstanceCount(category);
        if (result.category_instances != old_count + static_cast<int>(views.size())) {
            throw std::logic_error("memory: the agent did not append the taught views");
        }
        for (std::size_t i = 0; i < views.size(); ++i) {
            const int ordinal = old_count + static_cast<int>(i);
            const auto& stored = agent->method().Instance(position, ordinal).spin_images;
            if (stored.rows() != views[i].spin_images.rows() ||
                stored.cols() != views[i].spin_images.cols() ||
                !(stored.array() == views[i].spin_images.array()).all()) {
                throw std::logic_error("memory: the agent stored other features than taught");
            }
            result.instance_ids.push_back(
                store.AddInstance(row->id, ordinal, sources.empty() ? std::string() : sources[i],
                                  EncodeView(views[i])));
        }
        return result;
    }

    void CheckViews(std::span<const features::ViewFeatures> views,
                    std::span<const std::string> sources) const {
        if (views.empty()) throw InvalidArgument(Name() + ": no views to teach");
        if (!sources.empty() && sources.size() != views.size()) {
            throw InvalidArgument(Name() + ": " + std::to_string(sources.size()) + " sources for " +
                                  std::to_string(views.size()) + " views");
        }
        const int bins = params.features.Bins();
        const bool needs_esf = representation::ReadsEsf(params.method.method);
        for (std::size_t i = 0; i < views.size(); ++i) {
            const auto& view = views[i];
            const std::string label = sources.empty() ? "view " + std::to_string(i) : sources[i];
            if (view.spin_images.rows() == 0) {
                throw InvalidInput(label + ": no spin images (too few points?)");
            }
            if (view.spin_images.cols() != bins) {
                throw InvalidArgument(label + ": spin images of " +
                                      std::to_string(view.spin_images.cols()) +
                                      " bins; this memory uses " + std::to_string(bins));
            }
            if (!view.spin_images.allFinite()) {
                throw InvalidInput(label + ": spin images hold NaN or infinite values");
            }
            if (needs_esf && view.esf.size() != features::kEsfBins) {
                throw InvalidInput(label + ": no ESF histogram, which method " +
                                   params.method.method +
                                   " reads (extract with AgentParams::Extraction())");
            }
        }
    }
};

Memory::Memory(std::unique_ptr<State> state) : state_(std::move(state)) {}
Memory::~Memory() = default;
Memory::Memory(Memory&&) noexcept = default;
Memory& Memory::operator=(Memory&&) noexcept = default;

Memory Memory::Create(const std::filesystem::path& path, const learning::AgentParams& params,
                      const FeatureMatrix& pool, const std::string& pool_source,
                      std::chrono::milliseconds timeout, const std::string& vfs) {
    TimeoutMs(timeout);  // validates
    params.Validate();
    std::error_code error;
    if (std::filesystem::exists(std::filesystem::symlink_status(path, error))) {
        throw InvalidInput(path.string() + ": already exists; refusing to overwrite it");
    }
    learning::Agent agent(params, pool);
    ByteWriter out;
    agent.Save(out);
    ByteWriter caches;
    agent.SaveCaches(caches);
    const std::string now = detail::NowUtc();
    const detail::Fields meta = {{"method", params.method.method},
                                 {"pool", pool_source},
                                 {"created", now},
                                 {"modified", now},
                                 {"generation", "0"},
                                 {"oe3d_version", "0.1.0"}};
    detail::Store::CreateFile(path, meta, params.Fields(), out.bytes(), caches.bytes(), vfs);
    Memory memory = Open(path, Mode::kWrite, timeout, vfs);
    memory.state_->agent.emplace(std::move(agent));
    memory.state_->agent->SetThreads(memory.state_->threads);
    memory.state_->loaded_generation = 0;
    return memory;
}

Memory Memory::Open(const std::filesystem::path& path, Mode mode, std::chrono::milliseconds timeout,
                    const std::string& vfs) {
    auto state = std::unique_ptr<State>(
        new State{detail::Store::Open(path, mode == Mode::kWrite, TimeoutMs(timeout), vfs),
                  mode,
                  {},
                  std::nullopt,
                  -1});
    state->Read([&] {
        const std::string method = state->store.Meta("method");
        try {
            state->params = learning::AgentParams::RecordBase();
            for (const auto& [name, value] : state->store.Params()) state->params.Set(name, value);
            state->params.Validate();
        } catch (const InvalidArgument& problem) {
            throw FormatError(path.string() + ": corrupted memory file: parameter " +
                              problem.what());
        }
        if (state->params.method.method != method) {
            throw FormatError(path.string() + ": corrupted memory file: method '" + method +
                              "' disagrees with its parameters");
        }
        return 0;
    });
    return Memory(std::move(state));
}

TeachResult Memory::Teach(const std::string& category,
                          std::span<const features::ViewFeatures> views,
                          std::span<const std::string> sources) {
    ValidateCategoryName(category);
    state_->CheckViews(views, sources);
    TeachResult result;
    state_->Mutate(false, [&] {
        state_->AttachForTeach(category);
        const auto before = state_->store.FindCategory(category);
        const int old_count = before ? before->instances : 0;
        state_->agent->Teach(category, views);
        result = state_->AddRows(category, old_count, views, sources, !before);
    });
    return result;
}

learning::Recognition Memory::Recognize(const features::ViewFeatures& view) {
    state_->CheckViews(std::span(&view, 1), {});
    state_->Read([&] { return state_->EnsureCurrent(false); });
    return state_->agent->Recognize(view);
}

TeachResult Memory::Correct(const features::ViewFeatures& view, const std::string& true_category,
                            const std::string& source) {
    ValidateCategoryName(true_category);
    const std::string sources[1] = {source};
    state_->CheckViews(std::span(&view, 1), sources);
    TeachResult result;
    state_->Mutate(false, [&] {
        state_->AttachForTeach(true_category);
        const auto before = state_->store.FindCategory(true_category);
        const int old_count = before ? before->instances : 0;
        state_->agent->Correct(view, true_category);
        result = state_->AddRows(true_category, old_count, std::span(&view, 1), sources, !before);
    });
    return result;
}

void Memory::Forget(const std::string& category) {
    state_->Mutate(true, [&] {
        const auto row = state_->store.FindCategory(category);
        if (!row) {
            throw InvalidInput(state_->Name() + ": no category '" + category + "' to forget");
        }
        state_->agent->Forget(category);
        state_->store.RemoveCategory(row->id);
        state_->SyncCategories();
    });
}

void Memory::Rename(const std::string& old_name, const std::string& new_name) {
    ValidateCategoryName(new_name);
    state_->Mutate(true, [&] {
        const auto row = state_->store.FindCategory(old_name);
        if (!row) {
            throw InvalidInput(state_->Name() + ": no category '" + old_name + "' to rename");
        }
        if (state_->store.FindCategory(new_name)) {
            throw InvalidInput(state_->Name() + ": category '" + new_name + "' already exists");
        }
        state_->agent->Rename(old_name, new_name);
        state_->store.RenameCategory(row->id, new_name);
        state_->SyncCategories();
    });
}

void Memory::UpdateTopics() {
    state_->Mutate(true, [&] { state_->agent->UpdateTopics(); });
}

CompactResult Memory::Compact() {
    auto& state = *state_;
    state.RequireWrite();
    const auto size = [&] {
        std::error_code error;
        const auto bytes = std::filesystem::file_size(state.store.path(), error);
        if (error) throw IoError(state.Name() + ": cannot read its size: " + error.message());
        return static_cast<std::int64_t>(bytes);
    };
    CompactResult result;
    result.bytes_before = size();
    // The loaded agent and the contents it was read from stay valid: VACUUM keeps every row id,
    // so the manifests still name the chunks they named.
    state.store.Compact();
    result.bytes_after = size();
    return result;
}

std::vector<CategoryInfo> Memory::Categories() {
    return state_->Read([&] {
        std::vector<CategoryInfo> categories;
        for (const auto& row : state_->store.Categories()) {
            categories.push_back({row.name, row.instances});
        }
        return categories;
    });
}

std::vector<InstanceInfo> Memory::Instances(const std::string& category) {
    return state_->Read([&] {
        auto& store = state_->store;
        std::vector<detail::StoredCategory> categories;
        if (category.empty()) {
            categories = store.Categories();
        } else if (auto row = store.FindCategory(category)) {
            categories.push_back(std::move(*row));
        } else {
            throw InvalidInput(state_->Name() + ": no category '" + category + "'");
        }
        std::vector<InstanceInfo> instances;
        for (const auto& row : categories) {
            for (auto& stored : store.Instances(row.id)) {
                const std::string what = state_->Name() + ": instance " + std::to_string(stored.id);
                const int keypoints = KeypointCount(store.FeaturesPrefix(stored.id, 64), what);
                instances.push_back({stored.id, row.name, stored.ordinal, std::move(stored.source),
                                     std::move(stored.taught), keypoints});
            }
        }
        return instances;
    });
}

MemoryInfo Memory::Info() {
    return state_->Read([&] {
        auto& store = state_->store;
        MemoryInfo info;
        info.path = store.path();
        info.schema_version = store.SchemaVersion();
        info.method = store.Meta("method");
        info.params = store.Params();
        info.categories = static_cast<int>(store.Categories().size());
        info.instances = static_cast<int>(store.InstanceCount());
        std::error_code error;
        info.file_bytes = static_cast<std::int64_t>(std::filesystem::file_size(info.path, error));
        info.state_bytes = store.StateBytes();
        info.caches_bytes = store.CachesBytes();
        info.instance_bytes = store.InstanceBytes();
        info.generation = store.Generation();
        info.created = store.Meta("created");
        info.modified = store.Meta("modified");
        info.pool = store.Meta("pool");
        return info;
    });
}

const learning::AgentParams& Memory::params() const { return state_->params; }

const learning::Agent& Memory::agent() {
    state_->Read([&] { return state_->EnsureCurrent(true); });
    return *state_->agent;
}

bool Memory::Refresh() {
    return state_->Read([&] { return state_->EnsureCurrent(false); });
}

void Memory::SetThreads(int threads) {
    if (threads < kParamsThreads) throw InvalidArgument("memory: threads must be -1, 0 or more");
    state_->threads = threads;
    if (state_->agent) state_->agent->SetThreads(threads);
}

const std::filesystem::path& Memory::path() const { return state_->store.path(); }

Mode Memory::mode() const { return state_->mode; }

}  // namespace oe3d::memory
