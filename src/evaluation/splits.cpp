#include "oe3d/evaluation/splits.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/core/random.h"

namespace oe3d::evaluation {

SplitKind ParseSplitKind(std::string_view text) {
    if (text == "view") return SplitKind::kView;
    if (text == "instance") return SplitKind::kInstance;
    throw InvalidArgument("--split: expected view or instance, got '" + std::string(text) + "'");
}

std::string_view SplitKindName(SplitKind kind) {
    return kind == SplitKind::kView ? "view" : "instance";
}

namespace {

// Items (views or instances) of each category, in increasing index order.
// Dim: result[c] = items of category c.
std::vector<std::vector<int>> ItemsPerCategory(const LabelledSet& set, SplitKind kind) {
    std::vector<std::vector<int>> items(static_cast<std::size_t>(set.NumCategories()));
    if (kind == SplitKind::kView) {
        for (std::size_t v = 0; v < set.size(); ++v) {
            items[static_cast<std::size_t>(set.category[v])].push_back(static_cast<int>(v));
        }
        return items;
    }
    // Instances of each category, ordered by index; an instance belongs to one category.
    std::vector<int> owner(set.instance_names.size(), -1);
    for (std::size_t v = 0; v < set.size(); ++v) {
        const int i = set.instance[v];
        if (i == kNoInstance) {
            throw InvalidInput("instance split: view " +
                               (set.files.empty() ? std::to_string(v) : set.files[v].string()) +
                               " has no instance label");
        }
        auto& o = owner[static_cast<std::size_t>(i)];
        if (o != -1 && o != set.category[v]) {
            throw InvalidInput("instance split: instance '" +
                               set.instance_names[static_cast<std::size_t>(i)] +
                               "' has views in two categories");
        }
        o = set.category[v];
    }
    for (std::size_t i = 0; i < owner.size(); ++i) {
        if (owner[i] >= 0) items[static_cast<std::size_t>(owner[i])].push_back(static_cast<int>(i));
    }
    return items;
}

}  // namespace

std::vector<std::vector<std::size_t>> MakeFolds(const LabelledSet& set, int folds, SplitKind kind,
                                                std::uint64_t seed) {
    set.Validate("folds");
    if (folds < 2) throw InvalidArgument("--folds: need at least 2, got " + std::to_string(folds));
    if (kind == SplitKind::kInstance && !set.has_instances()) {
        throw InvalidInput(
            "instance split: the dataset lists no instances (no instances.tsv at its root)");
    }
    auto items = ItemsPerCategory(set, kind);
    if (kind == SplitKind::kInstance) {
        for (int c = 0; c < set.NumCategories(); ++c) {
            const auto n = items[static_cast<std::size_t>(c)].size();
            if (n > 0 && n < 2) {
                throw InvalidInput("instance split: category '" +
                                   set.category_names[static_cast<std::size_t>(c)] +
                                   "' has only one instance, so a training fold would lack it");
            }
        }
    }
    // Deal each category's shuffled items round-robin; the dealer continues across categories.
    std::vector<int> fold_of_item_owner;  // per view (kView) or instance (kInstance)
    fold_of_item_owner.assign(kind == SplitKind::kView ? set.size() : set.instance_names.size(),
                              -1);
    const Rng root(seed);
    std::size_t dealer = 0;
    for (int c = 0; c < set.NumCategories(); ++c) {
        auto& list = items[static_cast<std::size_t>(c)];
        Rng rng = root.Fork(static_cast<std::uint64_t>(c));
        rng.Shuffle(std::span<int>(list));
        for (const int item : list) {
            fold_of_item_owner[static_cast<std::size_t>(item)] =
                static_cast<int>(dealer % static_cast<std::size_t>(folds));
            ++dealer;
        }
    }
    std::vector<std::vector<std::size_t>> result(static_cast<std::size_t>(folds));
    for (std::size_t v = 0; v < set.size(); ++v) {
        const int item = kind == SplitKind::kView ? static_cast<int>(v) : set.instance[v];
        result[static_cast<std::size_t>(fold_of_item_owner[static_cast<std::size_t>(item)])]
            .push_back(v);
    }
    for (std::size_t f = 0; f < result.size(); ++f) {
        if (result[f].empty()) {
            throw InvalidArgument("--folds " + std::to_string(folds) + ": fold " +
                                  std::to_string(f) + " would be empty (only " +
                                  std::to_string(dealer) + " " +
                                  (kind == SplitKind::kView ? "views" : "instances") + ")");
        }
    }
    return result;
}

std::vector<std::size_t> Complement(std::size_t n, std::span<const std::size_t> test) {
    std::vector<std::size_t> rest;
    rest.reserve(n - std::min(n, test.size()));
    std::size_t t = 0;
    for (std::size_t v = 0; v < n; ++v) {
        if (t < test.size() && test[t] == v) {
            ++t;
        } else {
            rest.push_back(v);
        }
    }
    return rest;
}

namespace {

// The seeded order of the pool's candidates: `views` shuffled with Rng(seed), the first
// round(fraction * |views|) (at least one) kept.
std::vector<std::size_t> PoolOrder(std::span<const std::size_t> views, double fraction,
                                   std::uint64_t seed) {
    if (!(fraction > 0.0 && fraction <= 1.0)) {
        throw InvalidArgument("pool fraction must be in (0, 1], got " + std::to_string(fraction));
    }
    std::vector<std::size_t> pool(views.begin(), views.end());
    if (pool.empty()) return pool;
    Rng rng(seed);
    rng.Shuffle(std::span<std::size_t>(pool));
    const auto keep = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::llround(fraction * static_cast<double>(pool.size()))));
    pool.resize(std::min(keep, pool.size()));
    return pool;
}

}  // namespace

std::vector<std::size_t> SamplePool(std::span<const std::size_t> views, double fraction,
                                    std::uint64_t seed) {
    auto pool = PoolOrder(views, fraction, seed);
    std::sort(pool.begin(), pool.end());
    return pool;
}

std::vector<std::size_t> SamplePool(std::span<const std::size_t> views, double fraction,
                                    std::uint64_t seed, std::int64_t max_rows,
                                    const std::function<std::size_t(std::size_t)>& rows) {
    if (max_rows < 1) {
        throw InvalidArgument("pool: the most spin images must be at least 1, got " +
                              std::to_string(max_rows));
    }
    auto pool = PoolOrder(views, fraction, seed);
    std::size_t taken = 0;
    std::int64_t total = 0;
    while (taken < pool.size()) {
        const auto next = static_cast<std::int64_t>(rows(pool[taken]));
        if (taken > 0 && total + next > max_rows) break;
        total += next;
        ++taken;
    }
    pool.resize(taken);
    std::sort(pool.begin(), pool.end());
    return pool;
}

}  // namespace oe3d::evaluation
