#include "scales.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "oe3d/core/parallel.h"
#include "oe3d/core/random.h"

namespace oe3d::learning::detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A key per double that orders as the doubles do (for a search over the values of sorted lists).
std::uint64_t OrderKey(double value) {
    std::uint64_t bits;
    std::memcpy(&bits, &value, sizeof(bits));
    return (bits >> 63) != 0 ? ~bits : bits | (std::uint64_t{1} << 63);
}
double FromOrderKey(std::uint64_t key) {
    const std::uint64_t bits = (key >> 63) != 0 ? key & ~(std::uint64_t{1} << 63) : ~key;
    double value;
    std::memcpy(&value, &bits, sizeof(value));
    return value;
}

// The smallest value x of the sorted lists whose weight at or below it, sum over lists of
// weight(list) x count(list <= x), is at least `target` (a binary search over the values'
// order keys; every list sorted, non-empty, NaN-free).
double SmallestReaching(std::span<const std::span<const double>> lists,
                        std::span<const double> weights, double target) {
    std::uint64_t lo = std::numeric_limits<std::uint64_t>::max();
    std::uint64_t hi = 0;
    for (const auto list : lists) {
        lo = std::min(lo, OrderKey(list.front()));
        hi = std::max(hi, OrderKey(list.back()));
    }
    while (lo < hi) {
        const std::uint64_t mid = lo + (hi - lo) / 2;
        const double x = FromOrderKey(mid);
        double weight = 0.0;
        for (std::size_t l = 0; l < lists.size(); ++l) {
            const auto at_most = std::upper_bound(lists[l].begin(), lists[l].end(), x);
            weight += weights[l] * static_cast<double>(at_most - lists[l].begin());
        }
        if (weight >= target) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    return FromOrderKey(lo);
}

// Median of the union of sorted lists, exactly as the median of all their values: the middle
// value, or the mean of the two middle values for an even count; 0 for no values.
double MedianOfSorted(std::span<const std::span<const double>> lists) {
    std::size_t count = 0;
    for (const auto list : lists) count += list.size();
    if (count == 0) return 0.0;
    const std::vector<double> ones(lists.size(), 1.0);
    const std::size_t mid = count / 2;  // the (mid + 1)-th smallest, counting from 1
    const double median = SmallestReaching(lists, ones, static_cast<double>(mid + 1));
    if (count % 2 == 1) return median;
    return 0.5 * (median + SmallestReaching(lists, ones, static_cast<double>(mid)));
}

// Weighted median of the union of sorted lists, list l's values each of weight weights[l]: the
// smallest value whose weight at or below it reaches half of the total; 0 for no values.
double WeightedMedianOfSorted(std::span<const std::span<const double>> lists,
                              std::span<const double> weights) {
    double total = 0.0;
    for (std::size_t l = 0; l < lists.size(); ++l) {
        total += weights[l] * static_cast<double>(lists[l].size());
    }
    if (lists.empty()) return 0.0;
    return SmallestReaching(lists, weights, 0.5 * total);
}

}  // namespace

WithinLayout WithinLayout::Current(std::size_t slots) {
    WithinLayout layout;
    layout.lists.resize(slots);
    std::iota(layout.lists.begin(), layout.lists.end(), 0);
    layout.columns = layout.lists;
    return layout;
}

// The rows category c compares at sampling level `level`: every instance at level 0, else
// ceil(n / 2^level) of them (at least 2), a seeded sample drawn from the category's size alone:
// the same instances give the same rows whatever came before, and a sample is the start of
// every larger one.
std::vector<int> WithinDistances::RowsFor(const ScaleInputs& in, int c, int level) {
    const int n = in.method.NumInstances(c);
    if (n < 2) return {};
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    const std::int64_t share =
        (static_cast<std::int64_t>(n) + (std::int64_t{1} << level) - 1) >> level;
    const int count = static_cast<int>(std::clamp<std::int64_t>(share, 2, n));
    if (count == n) return all;
    Rng rng = Rng(in.seed ^ 0x5ca1e5ca1e5ca1e5ull).Fork(static_cast<std::uint64_t>(n));
    for (int r = 0; r < count; ++r) {
        const int pick = r + static_cast<int>(rng.Below(static_cast<std::uint64_t>(n - r)));
        std::swap(all[r], all[pick]);
    }
    all.resize(count);
    std::sort(all.begin(), all.end());
    return all;
}

// The within-category distances of `rows` of every category in `todo` (into out[c]).
void WithinDistances::Compare(const ScaleInputs& in, std::span<const int> todo,
                              const std::vector<std::vector<int>>& rows,
                              std::vector<std::optional<Category>>& out) {
    const std::size_t slots = 1 + in.channels.size();
    std::vector<std::pair<int, int>> flat;  // (category, row)
    for (const int c : todo) {
        auto& entry = out[c].emplace();
        entry.instances = in.method.NumInstances(c);
        entry.rows = rows[c];
        entry.sorted.resize(slots);
        entry.front_start.assign(entry.rows.size() + 1, 0);
        for (std::size_t r = 0; r < entry.rows.size(); ++r) flat.emplace_back(c, int(r));
    }
    // Per row: its distances in each slot (NaN: missing), and its front.
    std::vector<std::vector<std::vector<double>>> row_values(flat.size());
    std::vector<std::vector<double>> row_front(flat.size());
    ParallelForDynamic(flat.size(), in.method.Threads(), [&](std::size_t f) {
        const auto [c, r] = flat[f];
        const Category& entry = *out[c];
        const int i = entry.rows[r];
        const int n = entry.instances;
        std::vector<std::pair<int, int>> pairs;
        pairs.reserve(n - 1);
        for (int j = 0; j < n; ++j) {
            if (j != i) pairs.emplace_back(i, j);
        }
        auto& values = row_values[f];
        values.resize(slots);
        values[0] = in.method.PairDistances(c, pairs);
        for (std::size_t k = 0; k < in.channels.size(); ++k) {
            const HeldChannel& held = in.channels[k];
            const auto& of = held.values[c];
            auto& channel_values = values[1 + k];
            channel_values.assign(pairs.size(), kNaN);
            for (std::size_t p = 0; p < pairs.size(); ++p) {
                if (const auto d = held.channel->distance(of[i], of[pairs[p].second])) {
                    channel_values[p] = *d;
                }
            }
        }
        row_front[f] = Front(values);
    });
    for (std::size_t f = 0; f < flat.size(); ++f) {
        const auto [c, r] = flat[f];
        Category& entry = *out[c];
        for (std::size_t slot = 0; slot < slots; ++slot) {
            for (const double value : row_values[f][slot]) {
                const bool kept = slot == 0 ? std::isfinite(value) : !std::isnan(value);
                if (kept) entry.sorted[slot].push_back(value);
            }
        }
        entry.front.insert(entry.front.end(), row_front[f].begin(), row_front[f].end());
        entry.front_start[r + 1] = static_cast<std::uint32_t>(entry.front.size() / slots);
    }
    for (const int c : todo) {
        for (auto& values : out[c]->sorted) std::sort(values.begin(), values.end());
    }
}

// One row's front (Category::front): of its pairs (values[slot][p]; a shape that is NaN can
// never be the nearest), those that no other pair matches or beats in every slot, a missing
// channel counting 0. The combined distance grows with each slot's distance (floating-point
// division by a positive scale, multiplication by a positive weight and addition are
// monotonic), so its least value over the front is its least over every pair, bit for bit.
std::vector<double> WithinDistances::Front(const std::vector<std::vector<double>>& values) {
    const std::size_t slots = values.size();
    const std::size_t count = values[0].size();
    std::vector<std::size_t> order;
    order.reserve(count);
    for (std::size_t p = 0; p < count; ++p) {
        if (!std::isnan(values[0][p])) order.push_back(p);
    }
    const auto effective = [&](std::size_t slot, std::size_t p) {
        const double value = values[slot][p];
        return std::isnan(value) ? 0.0 : value;
    };
    // In increasing shape distance (ties by the other slots), each pair joins the front unless
    // a pair already in it is at most as far in every slot.
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        for (std::size_t slot = 0; slot < slots; ++slot) {
            const double x = effective(slot, a);
            const double y = effective(slot, b);
            if (x != y) return x < y;
        }
        return a < b;
    });
    std::vector<std::size_t> front;
    for (const std::size_t p : order) {
        bool dominated = false;
        for (const std::size_t q : front) {
            bool all = true;
            for (std::size_t slot = 0; slot < slots; ++slot) {
                if (effective(slot, q) > effective(slot, p)) {
                    all = false;
                    break;
                }
            }
            if (all) {
                dominated = true;
                break;
            }
        }
        if (!dominated) front.push_back(p);
    }
    std::vector<double> out;
    out.reserve(front.size() * slots);
    for (const std::size_t p : front) {
        for (std::size_t slot = 0; slot < slots; ++slot) out.push_back(values[slot][p]);
    }
    return out;
}

// Up to `budget` ordered pairs in all, every pair, medians over all of them. Beyond, at the
// smallest level L with at most budget x 2^L pairs, each category compares the ceil(n / 2^L)
// rows RowsFor samples (so between budget / 2 and budget pairs in all), and each pair is
// weighted by how many pairs of its category its row stands for (n / rows). The level changes
// only when the pairs double or halve, so a change compares again only the categories it
// changed, except at those steps.
Scales WithinDistances::Compute(const ScaleInputs& in, std::int64_t budget, bool kept) const {
    Scales fresh;
    const int categories = in.method.NumCategories();
    const std::size_t slots = 1 + in.channels.size();
    std::int64_t total = 0;
    for (int c = 0; c < categories; ++c) {
        const std::int64_t n = in.method.NumInstances(c);
        total += n * (n - 1);
    }
    int level = 0;
    for (std::int64_t limit = std::max<std::int64_t>(budget, 1); total > limit; ++level) {
        limit = limit > std::numeric_limits<std::int64_t>::max() / 2
                    ? std::numeric_limits<std::int64_t>::max()
                    : 2 * limit;
    }
    const bool exact = level == 0;
    std::vector<std::vector<int>> rows(categories);
    for (int c = 0; c < categories; ++c) rows[c] = RowsFor(in, c, level);
    std::vector<std::optional<Category>> scratch;
    auto& entries = kept ? categories_ : scratch;
    entries.resize(categories);
    if (kept) read_.resize(categories);
    std::vector<int> todo;
    for (int c = 0; c < categories; ++c) {
        if (kept && !entries[c] && !read_[c].span().empty()) entries[c] = Decode(in, c);
        const bool current = entries[c] && entries[c]->instances == in.method.NumInstances(c) &&
                             entries[c]->rows == rows[c];
        if (!current) {
            todo.push_back(c);
            if (kept) read_[c] = SharedBytes();
        }
    }
    Compare(in, todo, rows, entries);
    fresh.recomputed = static_cast<int>(todo.size());
    // Per slot: the median of every pair's distance (exact), or the weighted median of the
    // sampled rows' pairs, each weighted n / rows of its category.
    const auto median = [&](std::size_t slot) {
        std::vector<std::span<const double>> lists;
        std::vector<double> weights;
        for (int c = 0; c < categories; ++c) {
            const Category& entry = *entries[c];
            if (entry.rows.empty() || entry.sorted[slot].empty()) continue;
            lists.emplace_back(entry.sorted[slot]);
            weights.push_back(static_cast<double>(entry.instances) /
                              static_cast<double>(entry.rows.size()));
        }
        return exact ? MedianOfSorted(lists) : WeightedMedianOfSorted(lists, weights);
    };
    const bool combined = slots > 1;
    fresh.channels.assign(in.channels.size(), 1.0);
    if (combined) {
        const double s_shape = median(0);
        fresh.shape = s_shape > 0.0 ? s_shape : 1.0;
        for (std::size_t k = 0; k < in.channels.size(); ++k) {
            const double s = median(1 + k);
            fresh.channels[k] = s > 0.0 ? s : 1.0;
        }
    }
    // Category spreads under the combined distance (as the agent combines distances), each
    // row's least over its front.
    fresh.category_spread.assign(categories, 0.0);
    for (int c = 0; c < categories; ++c) {
        const Category& entry = *entries[c];
        if (entry.rows.empty()) continue;
        double sum = 0.0;
        for (std::size_t r = 0; r < entry.rows.size(); ++r) {
            double best = std::numeric_limits<double>::infinity();
            for (std::size_t p = entry.front_start[r]; p < entry.front_start[r + 1]; ++p) {
                const double* point = entry.front.data() + p * slots;
                double d = point[0];
                if (combined) {
                    d = d / fresh.shape;
                    for (std::size_t k = 0; k < in.channels.size(); ++k) {
                        if (!std::isnan(point[1 + k])) {
                            d += in.channels[k].weight * point[1 + k] / fresh.channels[k];
                        }
                    }
                }
                best = std::min(best, d);
            }
            sum += best;
        }
        fresh.category_spread[c] = sum / double(entry.rows.size());
    }
    fresh.sampled = !exact;
    return fresh;
}

// Category c's distances from read_[c] (its layout was checked when read, the values are
// checked here), each list and column put in its slot.
WithinDistances::Category WithinDistances::Decode(const ScaleInputs& in, int c) const {
    const std::size_t slots = 1 + in.channels.size();
    ByteReader bytes(read_[c].span(), what_ + ": within-category distances of " + in.names[c]);
    Category entry;
    entry.instances = static_cast<int>(bytes.Get<std::uint32_t>());
    const auto rows = bytes.GetArray<std::int32_t>();
    entry.rows.assign(rows.begin(), rows.end());
    entry.sorted.resize(slots);
    for (const int slot : layout_.lists) {
        auto values = bytes.GetArray<double>();
        for (std::size_t k = 0; k < values.size(); ++k) {
            const bool valid = std::isfinite(values[k]) && (slot == 0 || values[k] >= 0.0);
            if (!valid || (k > 0 && values[k] < values[k - 1])) {
                bytes.Fail("within-category distances out of order or out of range");
            }
        }
        if (slot >= 0) entry.sorted[slot] = std::move(values);
    }
    entry.front_start = bytes.GetArray<std::uint32_t>();
    const auto front = bytes.GetArray<double>();
    const std::size_t columns = layout_.columns.size();
    bool valid = entry.front_start.size() == entry.rows.size() + 1 &&
                 entry.front_start.front() == 0 &&
                 front.size() == std::size_t{entry.front_start.back()} * columns;
    for (std::size_t r = 0; valid && r < entry.rows.size(); ++r) {
        valid = entry.front_start[r] <= entry.front_start[r + 1];
    }
    if (!valid) bytes.Fail("within-category nearest distances of other rows");
    bytes.ExpectEnd();
    if (layout_.columns == WithinLayout::Current(slots).columns) {
        entry.front = front;
    } else {
        entry.front.assign(std::size_t{entry.front_start.back()} * slots, kNaN);
        for (std::size_t p = 0; p < entry.front_start.back(); ++p) {
            for (std::size_t column = 0; column < columns; ++column) {
                const int slot = layout_.columns[column];
                if (slot >= 0) entry.front[p * slots + slot] = front[p * columns + column];
            }
        }
    }
    return entry;
}

void WithinDistances::Encode(const Category& entry, ByteWriter& out) {
    out.Put<std::uint32_t>(static_cast<std::uint32_t>(entry.instances));
    const std::vector<std::int32_t> rows(entry.rows.begin(), entry.rows.end());
    out.PutArray<std::int32_t>(rows);
    for (const auto& values : entry.sorted) out.PutArray<double>(values);
    out.PutArray<std::uint32_t>(entry.front_start);
    out.PutArray<double>(entry.front);
}

void WithinDistances::Save(ByteWriter& out, const ScaleInputs& in, int c) const {
    const bool read = c < static_cast<int>(read_.size()) && !read_[c].span().empty();
    if (read && layout_ == WithinLayout::Current(1 + in.channels.size())) {
        out.PutShared(read_[c]);
        return;
    }
    Encode(read ? Decode(in, c) : *categories_[c], out);
}

bool WithinDistances::Complete(int categories) const {
    for (int c = 0; c < categories; ++c) {
        const bool compared = c < static_cast<int>(categories_.size()) && categories_[c];
        const bool read = c < static_cast<int>(read_.size()) && !read_[c].span().empty();
        if (!compared && !read) return false;
    }
    return true;
}

void WithinDistances::Changed(int c, bool only_its_category) {
    if (!only_its_category) {
        Clear();
        return;
    }
    const auto size = std::max(categories_.size(), static_cast<std::size_t>(c) + 1);
    categories_.resize(size);
    read_.resize(size);
    categories_[c].reset();
    read_[c] = SharedBytes();
}

void WithinDistances::Removed(int c, bool only_its_category) {
    if (!only_its_category) {
        Clear();
    } else if (c < static_cast<int>(categories_.size())) {
        categories_.erase(categories_.begin() + c);
        read_.erase(read_.begin() + c);
    }
}

void WithinDistances::Clear() {
    categories_.clear();
    read_.clear();
}

void WithinDistances::Read(ByteReader& in, std::span<const int> counts,
                           const WithinLayout& layout) {
    what_ = in.what();
    layout_ = layout;
    categories_.assign(counts.size(), std::nullopt);
    read_.clear();
    for (std::size_t c = 0; c < counts.size(); ++c) {
        const std::size_t start = in.offset();
        const auto n = in.Get<std::uint32_t>();
        if (n != static_cast<std::uint32_t>(counts[c])) {
            in.Fail("within-category distances of other instances");
        }
        const auto rows = in.GetArray<std::int32_t>();
        for (std::size_t r = 0; r < rows.size(); ++r) {
            if (rows[r] < 0 || rows[r] >= counts[c] || (r > 0 && rows[r] <= rows[r - 1])) {
                in.Fail("within-category distances of rows out of order");
            }
        }
        if (counts[c] < 2 && !rows.empty()) in.Fail("within-category distances of one instance");
        for (std::size_t k = 0; k < layout.lists.size(); ++k) {
            if (in.SkipArray<double>() > rows.size() * n) {
                in.Fail("within-category distances of other instances");
            }
        }
        if (in.SkipArray<std::uint32_t>() != rows.size() + 1) {
            in.Fail("within-category nearest distances of other rows");
        }
        in.SkipArray<double>();
        read_.push_back(in.KeepSince(start));
    }
}

}  // namespace oe3d::learning::detail
