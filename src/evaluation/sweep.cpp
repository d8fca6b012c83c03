#include "oe3d/evaluation/sweep.h"

#include <algorithm>
#include <exception>
#include <map>
#include <mutex>
#include <set>

#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/dictionary/kmeans.h"
#include "oe3d/evaluation/feature_cache.h"
#include "oe3d/evaluation/json_files.h"

namespace oe3d::evaluation {

using nlohmann::json;

std::size_t Grid::size() const {
    std::size_t n = 1;
    for (const auto& [name, values] : axes) n *= values.size();
    return n;
}

Grid ParseGrid(std::string_view text, const std::string& what) {
    nlohmann::ordered_json value;
    try {
        value = nlohmann::ordered_json::parse(text);
    } catch (const nlohmann::ordered_json::exception& error) {
        throw FormatError(what + ": not valid JSON (" + error.what() + ")");
    }
    if (!value.is_object() || !value.contains("grid") || !value["grid"].is_object()) {
        throw FormatError(what + ": expected an object with a \"grid\" object");
    }
    for (auto it = value.begin(); it != value.end(); ++it) {
        if (it.key() != "grid" && it.key() != "fixed" && it.key() != "comment") {
            throw FormatError(what + ": unknown member \"" + it.key() + "\"");
        }
    }
    Grid grid;
    if (value.contains("fixed")) {
        if (!value["fixed"].is_object()) throw FormatError(what + ": \"fixed\" is not an object");
        grid.fixed = json::parse(value["fixed"].dump());
    }
    for (auto it = value["grid"].begin(); it != value["grid"].end(); ++it) {
        if (!it.value().is_array() || it.value().empty()) {
            throw FormatError(what + ": grid parameter \"" + it.key() +
                              "\" needs a non-empty list");
        }
        if (grid.fixed.contains(it.key())) {
            throw FormatError(what + ": \"" + it.key() + "\" is both fixed and swept");
        }
        std::vector<json> values;
        for (const auto& v : it.value()) {
            if (!v.is_number() && !v.is_string()) {
                throw FormatError(what + ": grid parameter \"" + it.key() +
                                  "\" has a value that is neither a number nor a string");
            }
            values.push_back(json::parse(v.dump()));
        }
        grid.axes.emplace_back(it.key(), std::move(values));
    }
    return grid;
}

json GridConfig(const Grid& grid, std::size_t index) {
    json config = grid.fixed;
    std::size_t rest = index;
    for (auto it = grid.axes.rbegin(); it != grid.axes.rend(); ++it) {
        const auto& values = it->second;
        config[it->first] = values[rest % values.size()];
        rest /= values.size();
    }
    return config;
}

std::string ConfigHash(const json& config) {
    const std::string text = config.dump();
    return ContentHash(std::span<const std::uint8_t>(
                           reinterpret_cast<const std::uint8_t*>(text.data()), text.size()))
        .substr(0, 16);
}

Shard ParseShard(std::string_view text) {
    const auto slash = text.find('/');
    auto bad = [&]() {
        return InvalidArgument("--shard: expected i/N with 0 <= i < N, got '" + std::string(text) +
                               "'");
    };
    if (slash == std::string_view::npos) throw bad();
    Shard shard;
    try {
        std::size_t used = 0;
        const std::string index(text.substr(0, slash)), count(text.substr(slash + 1));
        shard.index = std::stoi(index, &used);
        if (used != index.size()) throw bad();
        shard.count = std::stoi(count, &used);
        if (used != count.size()) throw bad();
    } catch (const std::logic_error&) {
        throw bad();
    }
    if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) throw bad();
    return shard;
}

namespace {

bool Finished(const std::filesystem::path& file) {
    std::error_code error;
    if (!std::filesystem::exists(file, error)) return false;
    try {
        const auto value = ReadJson(file);
        return value.is_object() && value.contains("result");
    } catch (const Error&) {
        return false;  // a corrupt file is evaluated again
    }
}

}  // namespace

SweepStats RunSweep(const Grid& grid, const std::filesystem::path& out_dir, Shard shard, int jobs,
                    const EvaluateConfig& evaluate, const ProgressCallback& progress) {
    std::error_code error;
    std::filesystem::create_directories(out_dir, error);
    if (error) throw IoError(out_dir.string() + ": cannot create: " + error.message());
    SweepStats stats;
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < grid.size(); ++k) {
        if (!shard.Has(k)) continue;
        ++stats.in_shard;
        if (Finished(out_dir / (ConfigHash(GridConfig(grid, k)) + ".json"))) {
            ++stats.skipped;
        } else {
            todo.push_back(k);
        }
    }
    ProgressCounter counter(progress, "configuration", todo.size());
    // Configurations with the same features and protocol share their folds' shared
    // dictionaries (same V) and category dictionaries (same V^c): remembered, bit for bit.
    const dictionary::KMeansMemoScope memo(kSweepKMeansMemoBytes);
    std::mutex failures_mutex;
    ParallelForDynamic(todo.size(), jobs, [&](std::size_t i) {
        const auto config = GridConfig(grid, todo[i]);
        const auto hash = ConfigHash(config);
        const auto failed_file = out_dir / (hash + std::string(kFailedSuffix));
        std::string message;
        try {
            json record = {{"config", config},
                           {"hash", hash},
                           {"index", todo[i]},
                           {"result", evaluate(config)}};
            WriteJson(out_dir / (hash + ".json"), record);
            std::error_code ignored;
            std::filesystem::remove(failed_file, ignored);  // an earlier attempt's record
            const json::json_pointer accuracy("/result/accuracy/mean");
            counter.Finished(todo[i], record.contains(accuracy) && record[accuracy].is_number()
                                          ? record[accuracy].get<double>()
                                          : -1.0);
            return;
        } catch (const std::exception& failure) {
            message = failure.what();
        } catch (...) {
            message = "unknown error";
        }
        // Recorded, not lost: no <hash>.json is written, so a resumed sweep runs it again.
        try {
            WriteJson(failed_file,
                      {{"config", config}, {"hash", hash}, {"index", todo[i]}, {"error", message}});
        } catch (const std::exception& failure) {
            message += std::string(" (and its record was not written: ") + failure.what() + ")";
        }
        {
            std::lock_guard lock(failures_mutex);
            stats.failures.push_back({todo[i], hash, message});
        }
        counter.Failed(todo[i], message);
    });
    std::sort(stats.failures.begin(), stats.failures.end(),
              [](const auto& a, const auto& b) { return a.index < b.index; });
    stats.failed = stats.failures.size();
    stats.evaluated = todo.size() - stats.failed;
    return stats;
}

SweepSummary SummarizeSweep(const std::filesystem::path& out_dir, const std::string& metric) {
    std::error_code error;
    if (!std::filesystem::is_directory(out_dir, error)) {
        throw IoError(out_dir.string() + ": not a folder");
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(out_dir)) {
        if (entry.path().extension() == ".json") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    const json::json_pointer pointer(metric);
    std::vector<std::pair<json, double>> configs;
    std::set<std::string> finished;
    std::vector<std::pair<std::filesystem::path, json>> failed;
    for (const auto& file : files) {
        const auto name = file.filename().string();
        if (name.size() > kFailedSuffix.size() &&
            name.compare(name.size() - kFailedSuffix.size(), kFailedSuffix.size(), kFailedSuffix) ==
                0) {
            try {
                failed.emplace_back(file, ReadJson(file));
            } catch (const Error&) {
                failed.emplace_back(file, json::object());  // a torn record still counts
            }
            continue;
        }
        const auto value = ReadJson(file);
        if (!value.is_object() || !value.contains("config") || !value.contains("result")) continue;
        finished.insert(file.stem().string());
        const auto& result = value["result"];
        if (!result.contains(pointer) || !result[pointer].is_number()) {
            throw FormatError(file.string() + ": no number at " + metric);
        }
        configs.emplace_back(value["config"], result[pointer].get<double>());
    }
    SweepSummary summary;
    summary.configs = configs.size();
    for (const auto& [file, value] : failed) {
        const auto name = file.filename().string();
        const auto hash = name.substr(0, name.size() - kFailedSuffix.size());
        if (finished.count(hash) > 0) continue;  // failed once, finished since
        SweepSummary::Failure failure;
        failure.hash = hash;
        if (value.is_object() && value.contains("config")) failure.config = value["config"];
        failure.error = value.is_object() && value.contains("error") && value["error"].is_string()
                            ? value["error"].get<std::string>()
                            : "unreadable record " + file.string();
        summary.failures.push_back(std::move(failure));
    }
    if (configs.empty()) {
        throw InvalidInput(out_dir.string() + ": no finished configurations" +
                           (summary.failures.empty()
                                ? std::string()
                                : " (" + std::to_string(summary.failures.size()) +
                                      " failed, e.g. " + summary.failures.front().error + ")"));
    }
    // Parameters whose values differ among the configurations, in key order.
    std::map<std::string, std::map<std::string, std::pair<json, std::vector<double>>>> by_value;
    for (const auto& [config, score] : configs) {
        for (auto it = config.begin(); it != config.end(); ++it) {
            auto& slot = by_value[it.key()][it.value().dump()];
            slot.first = it.value();
            slot.second.push_back(score);
        }
    }
    for (const auto& [name, values] : by_value) {
        if (values.size() < 2) continue;
        std::vector<SweepSummary::Value> row;
        for (const auto& [text, entry] : values) {
            double sum = 0.0;
            for (const double s : entry.second) sum += s;
            row.push_back(
                {entry.first, sum / static_cast<double>(entry.second.size()), entry.second.size()});
        }
        std::sort(row.begin(), row.end(), [](const auto& a, const auto& b) {
            if (a.value.is_number() && b.value.is_number()) {
                return a.value.template get<double>() < b.value.template get<double>();
            }
            return a.value.dump() < b.value.dump();
        });
        summary.parameters.emplace_back(name, std::move(row));
    }
    const auto best =
        std::max_element(configs.begin(), configs.end(),
                         [](const auto& a, const auto& b) { return a.second < b.second; });
    summary.best_config = best->first;
    summary.best = best->second;
    return summary;
}

}  // namespace oe3d::evaluation
