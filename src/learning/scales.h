// The scales the agent's combined distance divides by, and the within-category distances they
// are estimated from (Agent::Scales, Agent::CategorySpreads).
//
// Each scale is the median of one distance (the method's shape distance, then each channel that
// is on) over the ordered pairs of distinct instances of one category: not over nearest
// neighbours, since a category's nearest neighbour is usually another view of the same physical
// object, whose colour distance is near zero, so that a nearest-neighbour colour scale would
// blow the colour term up. A category's spread is the mean over its instances of the combined
// distance to their nearest other instance. Up to a budget of pairs in all (the agent's is 2^17)
// every pair is compared; beyond, a seeded sample of each category's instances ("rows", as many
// per category as keep the pairs proportional to the category's) is compared with every other
// instance of their category (docs/memory.md measures the estimate). The distances are kept per
// category, so that a change compares again only the categories it changed, and saved with the
// agent's caches.
//
// The distances of a pair are in slots: 0 the shape distance, 1 + j the j-th channel that is on.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "channel.h"
#include "oe3d/core/bytes.h"
#include "oe3d/representation/method.h"

namespace oe3d::learning::detail {

// The agent's pair budget: every pair up to it, a seeded sample beyond.
inline constexpr std::int64_t kScalePairBudget = std::int64_t{1} << 17;

struct Scales {
    double shape = 1.0;            // 1 when no channel is on
    std::vector<double> channels;  // per channel on; 1 where no distance is positive
    // Dim: (categories); 0 for a category of one instance.
    std::vector<double> category_spread;
    bool sampled = false;  // from a sample of the pairs (beyond the budget)
    int recomputed = 0;    // the categories whose within-category distances were compared
};

// What the scales are computed from.
struct ScaleInputs {
    const representation::Method& method;   // the shape distances (PairDistances)
    std::span<const HeldChannel> channels;  // the channels that are on
    std::span<const std::string> names;     // the categories' (in error messages)
    std::uint64_t seed;                     // the method's: the sample's
};

// Where the sorted lists and the front columns of an encoding of within-category distances go:
// a slot each, or -1 (dropped: a channel that is off).
struct WithinLayout {
    std::vector<int> lists;
    std::vector<int> columns;

    // The layout the agent writes: a list and a column per slot.
    static WithinLayout Current(std::size_t slots);
    bool operator==(const WithinLayout&) const = default;
};

// The kept within-category distances of every category. Not thread-safe: the agent calls
// Compute under its cache lock, the rest under its writer's lock.
class WithinDistances {
  public:
    // The scales, from the kept distances of the categories that are current and comparing
    // the others (kept = true), or comparing every category afresh and keeping nothing.
    Scales Compute(const ScaleInputs& in, std::int64_t budget, bool kept) const;

    // After a change of category c (c = the count before: a new category): its distances are
    // stale, and every category's unless the method's changes stay within their category.
    void Changed(int c, bool only_its_category);
    // After category c was removed.
    void Removed(int c, bool only_its_category);
    void Clear();

    // True when Save can write every one of `categories` categories' distances.
    bool Complete(int categories) const;
    // Category c's distances in the caches (the bytes as read, when they still are and were
    // written in the current layout).
    void Save(ByteWriter& out, const ScaleInputs& in, int c) const;
    // Reads what Save wrote (or an earlier version, as `layout` lays it out) for every category
    // of counts[c] instances, checking its layout and keeping the bytes to decode when a change
    // first needs them (recognition does not).
    void Read(ByteReader& in, std::span<const int> counts, const WithinLayout& layout);

  private:
    // One category's distances: `rows` (sorted instance indices: every instance, or beyond the
    // budget a seeded sample) each compared with every other instance of the category.
    struct Category {
        int instances = 0;
        std::vector<int> rows;
        // Per slot: every row's distances to the other instances, sorted; shape the finite
        // ones, a channel those where both views have it. The medians are order statistics of
        // their union.
        std::vector<std::vector<double>> sorted;
        // Per row r: the distances to the instances that can be its nearest under the combined
        // distance whatever the scales (none of them is at least as far in every slot, a
        // channel missing on either view counting 0): front[front_start[r] .. front_start[r +
        // 1]), a value per slot each (NaN: the channel missing). The spreads are the means over
        // the rows of the least combined distance over these.
        std::vector<std::uint32_t> front_start;
        std::vector<double> front;
    };

    static std::vector<int> RowsFor(const ScaleInputs& in, int c, int level);
    static void Compare(const ScaleInputs& in, std::span<const int> todo,
                        const std::vector<std::vector<int>>& rows,
                        std::vector<std::optional<Category>>& out);
    static std::vector<double> Front(const std::vector<std::vector<double>>& values);
    Category Decode(const ScaleInputs& in, int c) const;
    static void Encode(const Category& category, ByteWriter& out);

    // categories_[c]: nullopt until compared (or after a change of category c); read_[c]: its
    // encoding as read from the caches (layout_), decoded when a change needs it.
    mutable std::vector<std::optional<Category>> categories_;
    mutable std::vector<SharedBytes> read_;
    WithinLayout layout_;
    std::string what_;  // what the caches were read as (the file, in error messages)
};

}  // namespace oe3d::learning::detail
