#include "oe3d/learning/agent.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>
#include <string>

#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/core/random.h"
#include "oe3d/core/text.h"
#include "oe3d/representation/distance.h"

namespace oe3d::learning {
namespace {

// Version 2 adds each instance's ESF histogram; version 3 (the size channel on) each instance's
// radius after its category's ESF histograms, which it holds when the ESF channel is on. An
// agent writes the oldest version that holds its state: without the ESF and size channels
// version 1, the layout from before the channels existed. Version 4 (kNoColourVersion) is
// version 1 without the colour histograms, which nothing reads when no channel is on: an agent
// without channels writes it, and reads both.
constexpr std::uint32_t kAgentVersion = 4;
constexpr std::uint32_t kNoColourVersion = 4;
// SaveCaches. Version 2 adds the ESF channel's scale; version 3 (the size channel on) the size
// scale after it, the ESF scale present when the ESF channel is on. Written in the oldest
// version that holds them, as the state is; version 4 (kWithinVersion) when the scales are.
constexpr std::uint32_t kCachesVersion = 4;

// The version of the state and caches of an agent with these channels.
std::uint32_t ChannelVersion(bool esf, bool size) { return size ? 3 : esf ? 2 : 1; }

// chi2 of two histograms of one channel; nullopt when either view lacks it (or they differ).
std::optional<double> ChannelDistance(const Vector& a, const Vector& b) {
    if (a.size() == 0 || b.size() != a.size()) return std::nullopt;
    return representation::ChiSquared({a.data(), std::size_t(a.size())},
                                      {b.data(), std::size_t(b.size())});
}

// The size channel's |log a - log b|; nullopt when either view has no radius (0, or anything
// but a positive finite number).
std::optional<double> SizeDistance(float a, float b) {
    if (!features::RadiusMeasured(a) || !features::RadiusMeasured(b)) return std::nullopt;
    return std::abs(std::log(static_cast<double>(a)) - std::log(static_cast<double>(b)));
}

// CurrentScales compares every pair of instances of a category up to this many pairs in all,
// and a seeded sample of them beyond (docs/memory.md measures the estimate).
constexpr std::int64_t kScalePairBudget = std::int64_t{1} << 17;
// SaveCaches version 4: version 3's scales, then each category's within-category distances
// (State::WithinCategory); written whenever the scales are, with every category's distances.
constexpr std::uint32_t kWithinVersion = 4;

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

// Median of the union of sorted lists, exactly as Median of all their values: the middle value,
// or the mean of the two middle values for an even count; 0 for no values.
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

// Mean of the k least values (k capped at the count); +inf for no values.
double MeanOfLeast(std::vector<double> values, int k) {
    if (values.empty()) return std::numeric_limits<double>::infinity();
    const std::size_t n = std::min(values.size(), static_cast<std::size_t>(std::max(k, 1)));
    std::partial_sort(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n),
                      values.end());
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += values[i];
    return sum / static_cast<double>(n);
}

}  // namespace

// Per-agent state. `lock` is the one-writer-many-readers lock; `cache_lock` guards the lazily
// learned distance scales, which concurrent readers may (re)compute.
struct Agent::State {
    AgentParams params;
    std::unique_ptr<representation::Method> method;
    std::vector<std::string> names;            // index = the method's category index
    std::vector<std::vector<Vector>> colours;  // colours[c][i], empty when the view had none
    // Each category's colour histograms as Save writes them (PutVector encodings in order,
    // checked when read), which Save writes back as they are (held where a loaded content has
    // them: ByteWriter::PutShared). With the colour channel off nothing else reads them but the
    // colour scale that the ESF channel records beside its own: colours[c] then stays empty,
    // and a memory open decodes none of them (2.9 MB at 10,000 instances). Without any channel
    // nothing reads them at all: they are neither kept nor saved (KeepsColours).
    std::vector<SharedBytes> raw_colours;
    std::vector<std::vector<Vector>> esfs;  // esfs[c][i], empty unless UsesEsf()
    // radii[c][i] (ViewFeatures::radius; 0 for a view without one), empty unless UsesSize().
    std::vector<std::vector<float>> radii;
    mutable std::shared_mutex lock;

    // The channels of the within-category distances, in this order.
    enum Channel { kShape, kColour, kEsf, kSize, kChannels };

    // Learned from the stored instances; recomputed when instances change (dirty).
    struct Scales {
        double shape = 1.0;   // median within-category nearest-neighbour shape distance
        double colour = 1.0;  // the same for the colour histograms
        double esf = 1.0;     // the same for the ESF histograms
        double size = 1.0;    // and the size channel's |log r_a - log r_b|
        // Dim: (categories); mean within-category nearest-neighbour combined distance, 0 when
        // the category has a single instance.
        std::vector<double> category_spread;
        bool sampled = false;  // from a sample of the pairs (beyond the budget)
        int recomputed = 0;    // categories whose within-category distances were compared
    };
    mutable std::mutex cache_lock;
    mutable bool dirty = true;
    mutable Scales scales;

    // One category's within-category distances, which the scales are the medians and means of:
    // `rows` (sorted instance indices: every instance, or beyond the pair budget a seeded sample)
    // each compared with every instance of the category. Kept (and saved in the caches) so that
    // a change compares again only the categories it changed.
    struct WithinCategory {
        int instances = 0;
        std::vector<int> rows;
        // Per channel (Channel; shape, colour with any channel on, esf and size with theirs):
        // every row's distances to the other instances, sorted; shape the finite ones, a channel
        // those where both views have it. The medians are order statistics of their union.
        std::array<std::vector<double>, kChannels> sorted;
        // Per row r: the distances to the instances that can be its nearest under the combined
        // distance whatever the scales (none of them is at least as far in every channel, a
        // channel missing on either view counting 0): front[front_start[r] .. front_start[r +
        // 1]), kChannels values each (NaN: the channel missing or not combined). The spreads
        // are the means over the rows of the least combined distance over these.
        std::vector<std::uint32_t> front_start;
        std::vector<double> front;
    };
    // within[c]: nullopt until compared (or after a change of category c); raw_within[c]: its
    // encoding as read from the caches, decoded when a change needs it (recognition does not).
    mutable std::vector<std::optional<WithinCategory>> within;
    mutable std::vector<SharedBytes> raw_within;
    std::string within_what;  // what the caches were read as (the file, in error messages)

    int Index(const std::string& name) const {
        const auto it = std::find(names.begin(), names.end(), name);
        return it == names.end() ? -1 : static_cast<int>(it - names.begin());
    }

    bool UsesColour() const { return params.colour_weight > 0.0; }
    bool UsesEsf() const { return params.esf_weight > 0.0; }
    bool UsesSize() const { return params.size_weight > 0.0; }
    bool UsesChannels() const { return UsesColour() || UsesEsf() || UsesSize(); }
    std::uint32_t Version() const { return ChannelVersion(UsesEsf(), UsesSize()); }
    // The colour histograms are read by the colour channel and by the scales of the other
    // channels (the colour scale they record beside their own), so by nothing without channels.
    bool KeepsColours() const { return UsesChannels(); }
    // The version Save writes (the caches keep Version()).
    std::uint32_t StateVersion() const { return KeepsColours() ? Version() : kNoColourVersion; }
    bool NeedsScales() const { return UsesChannels() || params.unknown_threshold > 0.0; }

    // Category c's colour histograms from raw_colours (the colour channel off).
    std::vector<Vector> DecodeColours(int c) const {
        ByteReader in(raw_colours[c].span(), "colour histograms");
        std::vector<Vector> decoded(static_cast<std::size_t>(method->NumInstances(c)));
        for (auto& colour : decoded) colour = in.GetVector();
        in.ExpectEnd();
        return decoded;
    }

    void RequireFeatures(const char* change) const {
        if (!method->HasFeatures()) {
            throw representation::FeaturesNotAttached(
                std::string(change) +
                ": the agent was restored without its instances' features (AttachFeatures "
                "first)");
        }
    }

    // Distances from a target (its shape distances, colour, ESF and radius) to every stored
    // instance, combined as shape / s_shape + w_colour chi2(colour) / s_colour + w_esf
    // chi2(esf) / s_esf + w_size |log r - log r_i| / s_size when a channel is on; a channel is
    // left out where either view lacks it.
    std::vector<std::vector<double>> Combined(std::vector<std::vector<double>> shape,
                                              const Vector& colour, const Vector& esf, float radius,
                                              const Scales& s) const {
        if (!UsesChannels()) return shape;
        for (std::size_t c = 0; c < shape.size(); ++c) {
            for (std::size_t i = 0; i < shape[c].size(); ++i) {
                double d = shape[c][i] / s.shape;
                if (UsesColour()) {
                    if (const auto chi2 = ChannelDistance(colour, colours[c][i])) {
                        d += params.colour_weight * *chi2 / s.colour;
                    }
                }
                if (UsesEsf()) {
                    if (const auto chi2 = ChannelDistance(esf, esfs[c][i])) {
                        d += params.esf_weight * *chi2 / s.esf;
                    }
                }
                if (UsesSize()) {
                    if (const auto log_ratio = SizeDistance(radius, radii[c][i])) {
                        d += params.size_weight * *log_ratio / s.size;
                    }
                }
                shape[c][i] = d;
            }
        }
        return shape;
    }

    // Brings the scales up to date (thread-safe for concurrent readers). The scales are medians
    // over the ordered pairs of distinct instances of one category (not nearest neighbours: a
    // category's nearest neighbour is usually another view of the same physical object, whose
    // colour distance is near zero, so a nearest-neighbour colour scale would blow the colour
    // term up), and the spreads means over instances of their nearest other instance. Up to
    // kScalePairBudget pairs in all, every pair (exactly as ever); beyond, a seeded sample of
    // each category's instances ("rows", as many per category as keep the pairs proportional to
    // the category's) compared with every other instance of their category.
    const Scales& CurrentScales() const {
        std::lock_guard guard(cache_lock);
        if (!dirty) return scales;
        scales = ComputeScales(kScalePairBudget, /*kept=*/true);
        dirty = false;
        return scales;
    }

    // The rows category c compares at sampling level `level` (State::ComputeScales): every
    // instance at level 0, else ceil(n / 2^level) of them (at least 2), a seeded sample drawn
    // from the category's size alone: the same instances give the same rows whatever came
    // before, and a sample is the start of every larger one.
    std::vector<int> RowsFor(int c, int level) const {
        const int n = method->NumInstances(c);
        if (n < 2) return {};
        std::vector<int> all(n);
        std::iota(all.begin(), all.end(), 0);
        const std::int64_t share =
            (static_cast<std::int64_t>(n) + (std::int64_t{1} << level) - 1) >> level;
        const int count = static_cast<int>(std::clamp<std::int64_t>(share, 2, n));
        if (count == n) return all;
        Rng rng =
            Rng(params.method.seed ^ 0x5ca1e5ca1e5ca1e5ull).Fork(static_cast<std::uint64_t>(n));
        for (int r = 0; r < count; ++r) {
            const int pick = r + static_cast<int>(rng.Below(static_cast<std::uint64_t>(n - r)));
            std::swap(all[r], all[pick]);
        }
        all.resize(count);
        std::sort(all.begin(), all.end());
        return all;
    }

    // The within-category distances of `rows` of every category in `todo` (into out[c]).
    void CompareWithin(std::span<const int> todo, const std::vector<std::vector<int>>& rows,
                       std::vector<std::optional<WithinCategory>>& out) const {
        // The colour scale is recorded with any channel on; with the colour channel off the
        // compared categories' histograms are decoded for it here.
        const bool colour_scale = UsesChannels();
        std::vector<std::vector<Vector>> decoded(out.size());
        std::vector<std::pair<int, int>> flat;  // (category, row)
        for (const int c : todo) {
            auto& entry = out[c].emplace();
            entry.instances = method->NumInstances(c);
            entry.rows = rows[c];
            entry.front_start.assign(entry.rows.size() + 1, 0);
            if (colour_scale && !UsesColour()) decoded[c] = DecodeColours(c);
            for (std::size_t r = 0; r < entry.rows.size(); ++r) flat.emplace_back(c, int(r));
        }
        // Per row: its distances in each channel (NaN: missing), and its front.
        std::vector<std::array<std::vector<double>, kChannels>> row_values(flat.size());
        std::vector<std::vector<double>> row_front(flat.size());
        ParallelForDynamic(flat.size(), method->Threads(), [&](std::size_t f) {
            const auto [c, r] = flat[f];
            const WithinCategory& entry = *out[c];
            const int i = entry.rows[r];
            const int n = entry.instances;
            const auto& colour_of = UsesColour() ? colours[c] : decoded[c];
            std::vector<std::pair<int, int>> pairs;
            pairs.reserve(n - 1);
            for (int j = 0; j < n; ++j) {
                if (j != i) pairs.emplace_back(i, j);
            }
            auto& values = row_values[f];
            values[kShape] = method->PairDistances(c, pairs);
            const double nan = std::numeric_limits<double>::quiet_NaN();
            for (int channel = kColour; channel < kChannels; ++channel) {
                values[channel].assign(pairs.size(), nan);
            }
            for (std::size_t p = 0; p < pairs.size(); ++p) {
                const int j = pairs[p].second;
                if (colour_scale) {
                    if (const auto chi2 = ChannelDistance(colour_of[i], colour_of[j])) {
                        values[kColour][p] = *chi2;
                    }
                }
                if (UsesEsf()) {
                    if (const auto chi2 = ChannelDistance(esfs[c][i], esfs[c][j])) {
                        values[kEsf][p] = *chi2;
                    }
                }
                if (UsesSize()) {
                    if (const auto log_ratio = SizeDistance(radii[c][i], radii[c][j])) {
                        values[kSize][p] = *log_ratio;
                    }
                }
            }
            row_front[f] = Front(values);
        });
        for (std::size_t f = 0; f < flat.size(); ++f) {
            const auto [c, r] = flat[f];
            WithinCategory& entry = *out[c];
            for (int channel = 0; channel < kChannels; ++channel) {
                if (!RecordsChannel(channel)) continue;
                for (const double value : row_values[f][channel]) {
                    const bool kept = channel == kShape ? std::isfinite(value) : !std::isnan(value);
                    if (kept) entry.sorted[channel].push_back(value);
                }
            }
            entry.front.insert(entry.front.end(), row_front[f].begin(), row_front[f].end());
            entry.front_start[r + 1] = static_cast<std::uint32_t>(entry.front.size() / kChannels);
        }
        for (const int c : todo) {
            for (auto& values : out[c]->sorted) std::sort(values.begin(), values.end());
        }
    }

    // The channels whose within-category distances the scales record: shape always, colour
    // with any channel on, ESF and size with theirs.
    bool RecordsChannel(int channel) const {
        switch (channel) {
            case kShape:
                return true;
            case kColour:
                return UsesChannels();
            case kEsf:
                return UsesEsf();
            default:
                return UsesSize();
        }
    }
    // The channels the combined distance adds (Combined): colour only with its channel on.
    bool CombinesChannel(int channel) const {
        return channel == kShape || (channel == kColour ? UsesColour() : RecordsChannel(channel));
    }

    // One row's front (WithinCategory::front): of its pairs (values[channel][p]; a shape that is
    // NaN can never be the nearest), those that no other pair matches or beats in every combined
    // channel, a missing channel counting 0; kChannels values each, NaN where not combined. The
    // combined distance grows with each channel's distance (floating-point division by a
    // positive scale, multiplication by a positive weight and addition are monotonic), so its
    // least value over the front is its least over every pair, bit for bit.
    std::vector<double> Front(const std::array<std::vector<double>, kChannels>& values) const {
        const std::size_t count = values[kShape].size();
        std::vector<std::size_t> order;
        order.reserve(count);
        for (std::size_t p = 0; p < count; ++p) {
            if (!std::isnan(values[kShape][p])) order.push_back(p);
        }
        const auto effective = [&](int channel, std::size_t p) {
            const double value = values[channel][p];
            return std::isnan(value) ? 0.0 : value;
        };
        std::vector<int> combined;
        for (int channel = 0; channel < kChannels; ++channel) {
            if (CombinesChannel(channel)) combined.push_back(channel);
        }
        // In increasing shape distance (ties by the other channels), each pair joins the front
        // unless a pair already in it is at most as far in every combined channel.
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            for (const int channel : combined) {
                const double x = effective(channel, a);
                const double y = effective(channel, b);
                if (x != y) return x < y;
            }
            return a < b;
        });
        std::vector<std::size_t> front;
        for (const std::size_t p : order) {
            bool dominated = false;
            for (const std::size_t q : front) {
                bool all = true;
                for (const int channel : combined) {
                    if (effective(channel, q) > effective(channel, p)) {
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
        out.reserve(front.size() * kChannels);
        for (const std::size_t p : front) {
            for (int channel = 0; channel < kChannels; ++channel) {
                out.push_back(CombinesChannel(channel) ? values[channel][p]
                                                       : std::numeric_limits<double>::quiet_NaN());
            }
        }
        return out;
    }

    // The scales from the within-category distances of every category: up to `budget` ordered
    // pairs in all, every pair, medians over all of them. Beyond, at the smallest level L with
    // at most budget x 2^L pairs, each category compares the ceil(n / 2^L) rows RowsFor samples
    // (so between budget / 2 and budget pairs in all), and each pair is weighted by how many
    // pairs of its category its row stands for (n / rows). The level changes only when the
    // pairs double or halve, so a change compares again only the categories it changed, except
    // at those steps. `kept`: use and update the kept distances (within); else compare every
    // category afresh and keep nothing.
    Scales ComputeScales(std::int64_t budget, bool kept) const {
        Scales fresh;
        const int categories = method->NumCategories();
        std::int64_t total = 0;
        for (int c = 0; c < categories; ++c) {
            const std::int64_t n = method->NumInstances(c);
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
        for (int c = 0; c < categories; ++c) rows[c] = RowsFor(c, level);
        std::vector<std::optional<WithinCategory>> scratch;
        auto& entries = kept ? within : scratch;
        entries.resize(categories);
        if (kept) raw_within.resize(categories);
        std::vector<int> todo;
        for (int c = 0; c < categories; ++c) {
            if (kept && !entries[c] && !raw_within[c].span().empty()) {
                entries[c] = DecodeWithin(c);  // raw_within[c] still what SaveWithin writes
            }
            const bool current = entries[c] && entries[c]->instances == method->NumInstances(c) &&
                                 entries[c]->rows == rows[c];
            if (!current) {
                todo.push_back(c);
                if (kept) raw_within[c] = SharedBytes();
            }
        }
        CompareWithin(todo, rows, entries);
        fresh.recomputed = static_cast<int>(todo.size());
        // Per channel: the median of every pair's distance (exact), or the weighted median of
        // the sampled rows' pairs, each weighted n / rows of its category.
        const auto median = [&](int channel) {
            std::vector<std::span<const double>> lists;
            std::vector<double> weights;
            for (int c = 0; c < categories; ++c) {
                const WithinCategory& entry = *entries[c];
                if (entry.rows.empty() || entry.sorted[channel].empty()) continue;
                lists.emplace_back(entry.sorted[channel]);
                weights.push_back(static_cast<double>(entry.instances) /
                                  static_cast<double>(entry.rows.size()));
            }
            return exact ? MedianOfSorted(lists) : WeightedMedianOfSorted(lists, weights);
        };
        if (UsesChannels()) {
            const double s_shape = median(kShape);
            const double s_colour = median(kColour);
            const double s_esf = UsesEsf() ? median(kEsf) : 0.0;
            const double s_size = UsesSize() ? median(kSize) : 0.0;
            fresh.shape = s_shape > 0.0 ? s_shape : 1.0;
            fresh.colour = s_colour > 0.0 ? s_colour : 1.0;
            fresh.esf = s_esf > 0.0 ? s_esf : 1.0;
            fresh.size = s_size > 0.0 ? s_size : 1.0;
        }
        // Category spreads under the combined distance (as Combined combines them), each row's
        // least over its front.
        fresh.category_spread.assign(categories, 0.0);
        for (int c = 0; c < categories; ++c) {
            const WithinCategory& entry = *entries[c];
            if (entry.rows.empty()) continue;
            double sum = 0.0;
            for (std::size_t r = 0; r < entry.rows.size(); ++r) {
                double best = std::numeric_limits<double>::infinity();
                for (std::size_t p = entry.front_start[r]; p < entry.front_start[r + 1]; ++p) {
                    const double* point = entry.front.data() + p * kChannels;
                    double d = point[kShape];
                    if (UsesChannels()) {
                        d = d / fresh.shape;
                        if (UsesColour() && !std::isnan(point[kColour])) {
                            d += params.colour_weight * point[kColour] / fresh.colour;
                        }
                        if (UsesEsf() && !std::isnan(point[kEsf])) {
                            d += params.esf_weight * point[kEsf] / fresh.esf;
                        }
                        if (UsesSize() && !std::isnan(point[kSize])) {
                            d += params.size_weight * point[kSize] / fresh.size;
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

    // A category's within-category distances as SaveWithin wrote them (raw_within[c]; the
    // layout was checked when read, the values are checked here).
    WithinCategory DecodeWithin(int c) const {
        ByteReader in(raw_within[c].span(),
                      within_what + ": within-category distances of " + names[c]);
        WithinCategory entry;
        entry.instances = static_cast<int>(in.Get<std::uint32_t>());
        const auto rows = in.GetArray<std::int32_t>();
        entry.rows.assign(rows.begin(), rows.end());
        for (int channel = 0; channel < kChannels; ++channel) {
            if (!RecordsChannel(channel)) continue;
            entry.sorted[channel] = in.GetArray<double>();
            const auto& values = entry.sorted[channel];
            for (std::size_t k = 0; k < values.size(); ++k) {
                const bool valid =
                    std::isfinite(values[k]) && (channel == kShape || values[k] >= 0.0);
                if (!valid || (k > 0 && values[k] < values[k - 1])) {
                    in.Fail("within-category distances out of order or out of range");
                }
            }
        }
        entry.front_start = in.GetArray<std::uint32_t>();
        entry.front = in.GetArray<double>();
        bool valid = entry.front_start.size() == entry.rows.size() + 1 &&
                     entry.front_start.front() == 0 &&
                     entry.front.size() == std::size_t{entry.front_start.back()} * kChannels;
        for (std::size_t r = 0; valid && r < entry.rows.size(); ++r) {
            valid = entry.front_start[r] <= entry.front_start[r + 1];
        }
        if (!valid) in.Fail("within-category nearest distances of other rows");
        in.ExpectEnd();
        return entry;
    }

    // Category c's within-category distances as the caches hold them (as read, when they are
    // still current).
    void SaveWithin(ByteWriter& out, int c) const {
        if (c < static_cast<int>(raw_within.size()) && !raw_within[c].span().empty()) {
            out.PutShared(raw_within[c]);
            return;
        }
        const WithinCategory& entry = *within[c];
        out.Put<std::uint32_t>(static_cast<std::uint32_t>(entry.instances));
        const std::vector<std::int32_t> rows(entry.rows.begin(), entry.rows.end());
        out.PutArray<std::int32_t>(rows);
        for (int channel = 0; channel < kChannels; ++channel) {
            if (RecordsChannel(channel)) out.PutArray<double>(entry.sorted[channel]);
        }
        out.PutArray<std::uint32_t>(entry.front_start);
        out.PutArray<double>(entry.front);
    }

    // True when SaveWithin has every category's distances (compared, or as read).
    bool HasWithin() const {
        const int categories = method->NumCategories();
        for (int c = 0; c < categories; ++c) {
            const bool compared = c < static_cast<int>(within.size()) && within[c];
            const bool read =
                c < static_cast<int>(raw_within.size()) && !raw_within[c].span().empty();
            if (!compared && !read) return false;
        }
        return true;
    }

    // After a change of category c (a new one when c is the count so far): its distances
    // are stale, and every category's when the method's change is not confined to c.
    void WithinChanged(int c) {
        const auto size = std::max(within.size(), static_cast<std::size_t>(c) + 1);
        within.resize(size);
        raw_within.resize(size);
        if (!method->ChangesOnlyItsCategory()) {
            AllWithinChanged();
            return;
        }
        within[c].reset();
        raw_within[c] = SharedBytes();
    }
    void AllWithinChanged() {
        within.clear();
        raw_within.clear();
    }

    // Reads what SaveWithin wrote for every category (of counts[c] instances), checking its
    // layout and keeping the bytes (raw_within) for DecodeWithin.
    void ReadWithin(ByteReader& in, std::span<const int> counts) {
        within_what = in.what();
        within.assign(counts.size(), std::nullopt);
        raw_within.clear();
        const std::size_t channels =
            1 + (UsesChannels() ? 1 : 0) + (UsesEsf() ? 1 : 0) + (UsesSize() ? 1 : 0);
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
            if (counts[c] < 2 && !rows.empty())
                in.Fail("within-category distances of one instance");
            for (std::size_t k = 0; k < channels; ++k) {
                if (in.SkipArray<double>() > rows.size() * n) {
                    in.Fail("within-category distances of other instances");
                }
            }
            if (in.SkipArray<std::uint32_t>() != rows.size() + 1) {
                in.Fail("within-category nearest distances of other rows");
            }
            in.SkipArray<double>();
            raw_within.push_back(in.KeepSince(start));
        }
    }

    // The categories whose stored features teaching `category` reads.
    std::vector<int> FeaturesNeededToTeach(const std::string& category) const {
        const int index = Index(category);
        std::vector<int> needed =
            method->FeaturesNeededToAdd(index < 0 ? method->NumCategories() : index);
        if (NeedsScales() && method->PairDistancesNeedFeatures()) {
            needed.resize(method->NumCategories());
            std::iota(needed.begin(), needed.end(), 0);
        }
        return needed;
    }

    void Add(int category, std::span<const features::ViewFeatures> views) {
        method->AddInstances(category, views);
        if (category == static_cast<int>(colours.size())) {
            colours.emplace_back();
            raw_colours.emplace_back();
            esfs.emplace_back();
            radii.emplace_back();
        }
        for (const auto& view : views) {
            if (UsesColour()) colours[category].push_back(view.colour);
            if (KeepsColours()) {
                ByteWriter encoded;
                encoded.PutVector(view.colour);
                raw_colours[category].Append(encoded.bytes());
            }
            esfs[category].push_back(UsesEsf() ? view.esf : Vector());
            // A radius not measured is kept as 0, which Save writes and ReadState accepts.
            const bool measured = features::RadiusMeasured(view.radius);
            if (UsesSize()) radii[category].push_back(measured ? view.radius : 0.0f);
        }
        WithinChanged(category);
        dirty = true;
    }
};

double NormalisedDistance(double distance, std::size_t category, std::span<const double> spreads) {
    double spread = spreads[category];
    if (!(spread > 0.0)) {
        // A single-instance category: the mean spread of the other categories.
        double sum = 0.0;
        int count = 0;
        for (double value : spreads) {
            if (value > 0.0) {
                sum += value;
                ++count;
            }
        }
        spread = count > 0 ? sum / count : 0.0;
    }
    return spread > 0.0 ? distance / spread : 0.0;
}

Agent::Agent(const AgentParams& params, const FeatureMatrix& pool)
    : state_(std::make_unique<State>()) {
    params.Validate();
    state_->params = params;
    state_->method = representation::CreateMethod(params.method, pool);
}

Agent::Agent(std::unique_ptr<State> state) : state_(std::move(state)) {}

Agent::~Agent() = default;
Agent::Agent(Agent&&) noexcept = default;
Agent& Agent::operator=(Agent&&) noexcept = default;

void Agent::Teach(const std::string& category, std::span<const features::ViewFeatures> views) {
    std::unique_lock guard(state_->lock);
    for (const int needed : state_->FeaturesNeededToTeach(category)) {
        if (!state_->method->HasFeatures(needed)) {
            throw representation::FeaturesNotAttached(
                "teach " + category + ": needs the features of category " + state_->names[needed] +
                ", and the agent was restored without them (AttachFeatures first)");
        }
    }
    if (category.empty() || category == kUnknown) {
        throw InvalidArgument("teach: '" + category + "' cannot be a category name");
    }
    if (views.empty()) throw InvalidArgument("teach " + category + ": no views");
    int index = state_->Index(category);
    if (index < 0) {
        state_->Add(state_->method->NumCategories(), views);
        state_->names.push_back(category);
    } else {
        state_->Add(index, views);
    }
}

Recognition Agent::Recognize(const features::ViewFeatures& view) const {
    std::shared_lock guard(state_->lock);
    const State& s = *state_;
    Recognition result;
    if (s.names.empty()) return result;
    static const State::Scales kUnit;
    const State::Scales& scales = s.NeedsScales() ? s.CurrentScales() : kUnit;
    const auto distances =
        s.Combined(s.method->Distances(view), view.colour, view.esf, view.radius, scales);
    std::vector<double> ocd(distances.size());
    for (std::size_t c = 0; c < distances.size(); ++c) {
        ocd[c] = MeanOfLeast(distances[c], s.params.k);
    }
    std::vector<std::size_t> order(ocd.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return ocd[a] < ocd[b]; });
    for (std::size_t c : order) result.ranking.push_back({s.names[c], ocd[c]});
    result.category = result.ranking.front().category;
    result.distance = result.ranking.front().distance;
    if (s.params.unknown_threshold > 0.0 &&
        NormalisedDistance(result.distance, order.front(), scales.category_spread) >
            s.params.unknown_threshold) {
        result.category = kUnknown;
    }
    return result;
}

void Agent::Correct(const features::ViewFeatures& view, const std::string& true_category) {
    Teach(true_category, std::span<const features::ViewFeatures>(&view, 1));
}

void Agent::UpdateTopics() {
    std::unique_lock guard(state_->lock);
    state_->RequireFeatures("update topics");
    state_->method->UpdateTopics();
    state_->AllWithinChanged();
    state_->dirty = true;
}

void Agent::Forget(const std::string& category) {
    std::unique_lock guard(state_->lock);
    state_->RequireFeatures("forget");
    const int index = state_->Index(category);
    if (index < 0) throw InvalidArgument("forget: no category '" + category + "'");
    state_->method->RemoveCategory(index);
    state_->names.erase(state_->names.begin() + index);
    state_->colours.erase(state_->colours.begin() + index);
    state_->raw_colours.erase(state_->raw_colours.begin() + index);
    state_->esfs.erase(state_->esfs.begin() + index);
    state_->radii.erase(state_->radii.begin() + index);
    if (!state_->method->ChangesOnlyItsCategory()) {
        state_->AllWithinChanged();
    } else if (index < static_cast<int>(state_->within.size())) {
        state_->within.erase(state_->within.begin() + index);
        state_->raw_within.erase(state_->raw_within.begin() + index);
    }
    state_->dirty = true;
}

void Agent::Rename(const std::string& old_name, const std::string& new_name) {
    std::unique_lock guard(state_->lock);
    state_->RequireFeatures("rename");
    const int index = state_->Index(old_name);
    if (index < 0) throw InvalidArgument("rename: no category '" + old_name + "'");
    if (new_name.empty() || new_name == kUnknown) {
        throw InvalidArgument("rename: '" + new_name + "' cannot be a category name");
    }
    if (new_name == old_name) return;
    if (state_->Index(new_name) >= 0) {
        throw InvalidArgument("rename: a category '" + new_name + "' exists already");
    }
    state_->names[index] = new_name;
}

std::vector<std::string> Agent::Categories() const {
    std::shared_lock guard(state_->lock);
    return state_->names;
}

std::vector<double> Agent::CategorySpreads() const {
    std::shared_lock guard(state_->lock);
    return state_->CurrentScales().category_spread;
}

DistanceScales Agent::Scales() const {
    std::shared_lock guard(state_->lock);
    const auto& scales = state_->CurrentScales();
    return {scales.shape,           scales.colour,  scales.esf,       scales.size,
            scales.category_spread, scales.sampled, scales.recomputed};
}

DistanceScales Agent::ComputeScales(std::int64_t pair_budget) const {
    std::shared_lock guard(state_->lock);
    const auto scales = state_->ComputeScales(pair_budget, /*kept=*/false);
    return {scales.shape,           scales.colour,  scales.esf,       scales.size,
            scales.category_spread, scales.sampled, scales.recomputed};
}

int Agent::InstanceCount(const std::string& category) const {
    std::shared_lock guard(state_->lock);
    const int index = state_->Index(category);
    return index < 0 ? 0 : state_->method->NumInstances(index);
}

int Agent::TotalInstances() const {
    std::shared_lock guard(state_->lock);
    int total = 0;
    for (int c = 0; c < state_->method->NumCategories(); ++c) {
        total += state_->method->NumInstances(c);
    }
    return total;
}

const AgentParams& Agent::params() const { return state_->params; }
const representation::Method& Agent::method() const { return *state_->method; }

void Agent::Save(ByteWriter& out) const {
    std::shared_lock guard(state_->lock);
    const bool esf = state_->UsesEsf();
    out.Header("OEAG", state_->StateVersion());
    const auto fields = state_->params.Fields();
    out.Put<std::uint64_t>(fields.size());
    for (const auto& [name, value] : fields) {
        out.PutString(name);
        out.PutString(value);
    }
    out.Put<std::uint64_t>(state_->names.size());
    for (std::size_t c = 0; c < state_->names.size(); ++c) {
        out.PutString(state_->names[c]);
        out.Put<std::uint64_t>(
            static_cast<std::uint64_t>(state_->method->NumInstances(static_cast<int>(c))));
        if (state_->KeepsColours()) out.PutShared(state_->raw_colours[c]);
        if (esf) {
            for (const auto& histogram : state_->esfs[c]) out.PutVector(histogram);
        }
        if (state_->UsesSize()) out.PutArray<float>(state_->radii[c]);
    }
    state_->method->Save(out);
}

// Reads what Save wrote up to the method's state, checking it holds counts[c] instances of
// category c.
std::unique_ptr<Agent::State> Agent::ReadState(ByteReader& in, std::span<const int> counts) {
    const std::uint32_t version = in.ExpectHeader("OEAG", kAgentVersion);
    AgentParams params = AgentParams::RecordBase();
    const auto field_count = in.Get<std::uint64_t>();
    if (field_count > 1000) in.Fail("implausible parameter count");
    for (std::uint64_t f = 0; f < field_count; ++f) {
        const std::string name = in.GetString();
        const std::string value = in.GetString();
        try {
            params.Set(name, value);
        } catch (const InvalidArgument& error) {
            in.Fail(std::string("bad parameter: ") + error.what());
        }
    }
    try {
        params.Validate();
    } catch (const InvalidArgument& error) {
        in.Fail(std::string("bad parameters: ") + error.what());
    }
    auto state = std::make_unique<State>();
    state->params = params;
    // Version 4 is version 1 without the colour histograms; an agent without channels reads
    // both (and writes version 4 from then on).
    const bool colours_saved = version != kNoColourVersion;
    if (version != state->Version() && !(version == kNoColourVersion && !state->UsesChannels())) {
        in.Fail("a state of another ESF or size channel setting");
    }
    const auto categories = in.Get<std::uint64_t>();
    if (categories != counts.size()) {
        in.Fail("saved " + std::to_string(categories) + " categories, given views for " +
                std::to_string(counts.size()));
    }
    for (std::uint64_t c = 0; c < categories; ++c) {
        state->names.push_back(in.GetString());
        const auto count = in.Get<std::uint64_t>();
        if (count != static_cast<std::uint64_t>(counts[c])) {
            in.Fail("category " + state->names.back() + ": saved " + std::to_string(count) +
                    " instances, given " + std::to_string(counts[c]));
        }
        // Histograms: a huge bin would make chi2 inf / inf = NaN.
        auto histograms = [&](const char* channel) {
            std::vector<Vector> channel_of(count);
            for (auto& histogram : channel_of) {
                histogram = in.GetVector();
                if (!representation::BinsInUnitRange(
                        {histogram.data(), std::size_t(histogram.size())})) {
                    in.Fail(std::string("a ") + channel + " histogram has a bin outside [0, 1]");
                }
            }
            return channel_of;
        };
        if (!colours_saved) {
            state->colours.emplace_back();
            state->raw_colours.emplace_back();
        } else if (state->UsesColour()) {
            const std::size_t start = in.offset();
            state->colours.push_back(histograms("colour"));
            state->raw_colours.push_back(in.KeepSince(start));
        } else {
            // Checked as histograms() checks them, kept as they are (State::raw_colours).
            const std::size_t start = in.offset();
            std::vector<float> bins;
            for (std::uint64_t i = 0; i < count; ++i) {
                const auto n = in.Get<std::uint64_t>();
                if (n > (in.size() - in.offset()) / sizeof(float)) {
                    in.Fail("array length past the end");
                }
                const auto bytes = in.Take(static_cast<std::size_t>(n) * sizeof(float));
                bins.resize(static_cast<std::size_t>(n));
                if (n > 0) std::memcpy(bins.data(), bytes.data(), bytes.size());
                if (!representation::BinsInUnitRange(bins)) {
                    in.Fail("a colour histogram has a bin outside [0, 1]");
                }
            }
            state->colours.emplace_back();
            // Without channels a version 1 state's histograms are checked and dropped.
            state->raw_colours.push_back(state->KeepsColours() ? in.KeepSince(start)
                                                               : SharedBytes());
        }
        // Version 1 (before the ESF channel): no ESF histograms.
        state->esfs.push_back(state->UsesEsf() ? histograms("ESF") : std::vector<Vector>(count));
        state->radii.emplace_back();
        if (state->UsesSize()) {
            state->radii.back() = in.GetArray<float>();
            if (state->radii.back().size() != count) in.Fail("radii of other instances");
            for (const float radius : state->radii.back()) {
                if (!features::RadiusStorable(radius)) {
                    in.Fail("a radius that is negative or not finite");
                }
            }
        }
    }
    state->method = representation::CreateEmptyMethod(params.method);
    return state;
}

Agent Agent::Load(ByteReader& in, std::vector<std::vector<features::ViewFeatures>> views) {
    std::vector<int> counts;
    for (const auto& category : views) counts.push_back(static_cast<int>(category.size()));
    auto state = ReadState(in, counts);
    state->method->Load(in, std::move(views));
    return Agent(std::move(state));
}

void Agent::SaveCaches(ByteWriter& out) const {
    std::shared_lock guard(state_->lock);
    const bool with_scales = state_->NeedsScales();
    const State::Scales* scales = with_scales ? &state_->CurrentScales() : nullptr;
    // Scales restored from caches older than version 4 come without the distances they were
    // taken from: written back as they were read until a change compares them.
    const bool with_within = with_scales && state_->HasWithin();
    out.Header("OEAC", with_within ? kWithinVersion : state_->Version());
    if (with_within) {
        out.Put<std::uint8_t>((state_->UsesEsf() ? 1 : 0) | (state_->UsesSize() ? 2 : 0));
    } else {
        out.Put<std::uint8_t>(with_scales ? 1 : 0);
    }
    if (with_scales) {
        out.Put<double>(scales->shape);
        out.Put<double>(scales->colour);
        if (state_->UsesEsf()) out.Put<double>(scales->esf);
        if (state_->UsesSize()) out.Put<double>(scales->size);
        out.PutArray<double>(scales->category_spread);
    }
    if (with_within) {
        for (int c = 0; c < state_->method->NumCategories(); ++c) state_->SaveWithin(out, c);
    }
    state_->method->SaveCaches(out);
}

std::optional<Agent> Agent::LoadWithoutFeatures(ByteReader& state_in, ByteReader& caches,
                                                std::span<const int> counts) {
    return LoadWithoutFeatures(
        state_in, [&caches]() -> ByteReader& { return caches; }, counts);
}

std::optional<Agent> Agent::LoadWithoutFeatures(ByteReader& state_in,
                                                const representation::CachesSource& caches_source,
                                                std::span<const int> counts) {
    auto state = ReadState(state_in, counts);
    // The agent's part of the caches comes first: read when the method first asks for its part
    // (after it decoded its state), or after the method when it asked for none.
    ByteReader* reader = nullptr;
    const auto agent_caches = [&]() -> ByteReader& {
        if (reader != nullptr) return *reader;
        reader = &caches_source();
        ByteReader& caches = *reader;
        const std::uint32_t version = caches.ExpectHeader("OEAC", kCachesVersion);
        const bool with_within = version == kWithinVersion;
        bool with_scales = false;
        if (with_within) {
            const auto channels = caches.Get<std::uint8_t>();
            if (channels != ((state->UsesEsf() ? 1 : 0) | (state->UsesSize() ? 2 : 0))) {
                caches.Fail("caches of another ESF or size channel setting");
            }
            if (!state->NeedsScales()) caches.Fail("distance scales the agent does not use");
            with_scales = true;
        } else {
            if (version != state->Version()) {
                caches.Fail("caches of another ESF or size channel setting");
            }
            with_scales = caches.Get<std::uint8_t>() != 0;
        }
        if (with_scales) {
            state->scales.shape = caches.Get<double>();
            state->scales.colour = caches.Get<double>();
            if (state->UsesEsf()) state->scales.esf = caches.Get<double>();
            if (state->UsesSize()) state->scales.size = caches.Get<double>();
            state->scales.category_spread = caches.GetArray<double>();
            if (state->scales.category_spread.size() != counts.size()) {
                caches.Fail("distance scales of other categories");
            }
            // What CurrentScales makes: positive scales, finite non-negative spreads.
            bool plausible = state->scales.shape > 0.0 && std::isfinite(state->scales.shape) &&
                             state->scales.colour > 0.0 && std::isfinite(state->scales.colour) &&
                             state->scales.esf > 0.0 && std::isfinite(state->scales.esf) &&
                             state->scales.size > 0.0 && std::isfinite(state->scales.size);
            for (const double spread : state->scales.category_spread) {
                plausible = plausible && spread >= 0.0 && std::isfinite(spread);
            }
            if (!plausible) caches.Fail("implausible distance scales");
            if (with_within) state->ReadWithin(caches, counts);
            state->dirty = false;
        } else if (state->NeedsScales()) {
            caches.Fail("the distance scales are missing");
        }
        return caches;
    };
    if (!state->method->LoadWithoutFeatures(state_in, agent_caches, counts)) return std::nullopt;
    agent_caches();
    return Agent(std::move(state));
}

void Agent::AttachFeatures(std::vector<std::vector<features::ViewFeatures>> views) {
    std::unique_lock guard(state_->lock);
    state_->method->AttachFeatures(std::move(views));
}

bool Agent::HasFeatures() const {
    std::shared_lock guard(state_->lock);
    return state_->method->HasFeatures();
}

std::vector<int> Agent::FeaturesNeededToTeach(const std::string& category) const {
    std::shared_lock guard(state_->lock);
    return state_->FeaturesNeededToTeach(category);
}

void Agent::AttachFeatures(int category, std::vector<features::ViewFeatures> views) {
    std::unique_lock guard(state_->lock);
    state_->method->AttachFeatures(category, std::move(views));
}

bool Agent::HasFeatures(int category) const {
    std::shared_lock guard(state_->lock);
    return state_->method->HasFeatures(category);
}

void Agent::SetThreads(int threads) {
    std::unique_lock guard(state_->lock);
    state_->method->SetThreads(threads);
}

}  // namespace oe3d::learning
