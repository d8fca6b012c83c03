// The open-ended learning agent: instance-based learning and recognition (IBL) over any
// representation::Method. A teacher teaches a category, asks, and corrects wrong answers.
//
// Recognition: the object-category distance (OCD) is the least distance from the target to
// the category's stored instances (mean of the k least with k > 1); the answer is the
// category of least OCD, "unknown" when no category is known (or, with an unknown threshold,
// when the normalised OCD is above it).
//
// Threading: one writer, many readers. Recognize and every const member may run on many
// threads at once; Teach, Correct, UpdateTopics, Forget and Rename take an exclusive lock.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/features/features.h"
#include "oe3d/representation/method.h"

namespace oe3d::learning {

inline constexpr const char* kUnknown = "unknown";

struct AgentParams {
    features::FeatureParams features;
    representation::MethodParams method;
    int k = 1;  // k of k-NN for the OCD (1 = the paper's nearest instance)
    // The channels beside the method's distance, each on when its weight is above 0. All 0 =
    // the method's distance alone (the paper); else d = shape / s_shape + colour_weight
    // chi2(colour) / s_colour + esf_weight chi2(esf) / s_esf + size_weight |log r - log r_i| /
    // s_size (r: ViewFeatures::radius), each scale the median of its channel's distances over
    // every ordered pair of distinct stored instances of one category (up to 2^17 pairs in all;
    // beyond, over a seeded sample of each category's instances against the rest of their
    // category, see docs/memory.md); a channel a view lacks adds nothing.
    double colour_weight = 0.0;      // the colour channel (ViewFeatures::colour)
    double unknown_threshold = 0.0;  // 0 = off; else answer unknown above this normalised OCD
    double esf_weight = 0.0;         // the ESF channel (ViewFeatures::esf)
    double size_weight = 0.0;        // the size channel (ViewFeatures::radius)

    void Validate() const;
    // True when the method (esf) or the ESF channel reads ViewFeatures::esf.
    bool ReadsEsf() const;
    // The feature parameters to extract this agent's views with: `features`, with esf on
    // when ReadsEsf(). Every caller that extracts features for an agent uses this.
    features::FeatureParams Extraction() const;
    // Every field of features, method and the agent, as (name, text value).
    std::vector<std::pair<std::string, std::string>> Fields() const;
    void Set(std::string_view name, std::string_view value);
    // What a saved record of Fields() is read onto (representation::MethodParams::RecordBase).
    static AgentParams RecordBase();

    // True when `method` reads field `field` (a name of Fields()): the method's own fields as
    // representation::UsesParameter says, the feature and agent fields for every method.
    // InvalidArgument for an unknown method or field.
    static bool UsesParameter(std::string_view method, std::string_view field);
    // Throws InvalidArgument when a field in `given` (names of Fields(), the ones the user set
    // explicitly) is one method.method ignores, naming the methods that read it, e.g. "agent
    // parameter specific_neighbours: not used by method bow (used by local-lda, hybrid)"; and
    // esf_samples / esf_seed when nothing reads ESF, colour_space / colour_bins when
    // colour_weight is 0.
    void RejectIgnored(std::span<const std::string> given) const;
};

// The feature parameters to extract views with for several agents evaluated on the same views
// (one per method): the first's Extraction(), with ESF on when any of them reads it. The agents
// must share their feature fields.
features::FeatureParams Extraction(std::span<const AgentParams> params);

struct CategoryScore {
    std::string category;
    double distance = 0.0;
};

struct Recognition {
    std::string category = kUnknown;     // kUnknown when nothing is known or the answer is rejected
    double distance = 0.0;               // OCD of the answer (of the nearest category when unknown)
    std::vector<CategoryScore> ranking;  // every known category, nearest first
};

// The unknown rule's normalised distance: `distance` over spreads[category], or, when that is
// not positive, over the mean of the positive spreads; 0 when no spread is positive. Recognize
// answers unknown when this exceeds unknown_threshold (scene::UnknownRule applies it after).
double NormalisedDistance(double distance, std::size_t category, std::span<const double> spreads);

// The scales the channels and the unknown rule divide by (Agent::Scales).
struct DistanceScales {
    double shape = 1.0;   // median within-category shape distance (1 when no channel is on)
    double colour = 1.0;  // the same for the colour histograms (1 with the colour channel off)
    double esf = 1.0;     // and the ESF histograms
    double size = 1.0;    // and the size channel's |log r_a - log r_b|
    std::vector<double> category_spread;  // Agent::CategorySpreads
    bool sampled = false;  // estimated from a sample of the pairs (more than 2^17 of them)
};

namespace detail {
struct AgentProbe;  // what the tests measure of an agent (src/learning/agent_probe.h)
}  // namespace detail

class Agent {
  public:
    // `pool` is the spin images of the pool views (representation::StackPool; may be empty
    // for the methods that do not representation::NeedsPool).
    Agent(const AgentParams& params, const FeatureMatrix& pool);
    ~Agent();
    Agent(Agent&&) noexcept;
    Agent& operator=(Agent&&) noexcept;

    // Teaches `views` as instances of `category`, creating it when new.
    void Teach(const std::string& category, std::span<const features::ViewFeatures> views);
    Recognition Recognize(const features::ViewFeatures& view) const;
    // The teacher's correction: `view` is an instance of `true_category` (stored as one).
    void Correct(const features::ViewFeatures& view, const std::string& true_category);
    void UpdateTopics();
    void Forget(const std::string& category);
    void Rename(const std::string& old_name, const std::string& new_name);

    std::vector<std::string> Categories() const;
    // What the unknown threshold divides an OCD by: per category (Categories() order), the mean
    // over its instances of the distance, combined as Recognize combines distances, to their
    // nearest other instance; 0 for a category of one instance. Learned lazily from the stored
    // instances (and cached: SaveCaches keeps them when colour or the threshold is on).
    std::vector<double> CategorySpreads() const;
    // The current scales (computed as Recognize uses them, and cached).
    DistanceScales Scales() const;
    int InstanceCount(const std::string& category) const;
    int TotalInstances() const;
    const AgentParams& params() const;
    const representation::Method& method() const;

    // Saves everything but the instances' features (see Method::Save); Load takes them back
    // as views[c][i], in the order of Categories().
    void Save(ByteWriter& out) const;
    static Agent Load(ByteReader& in, std::vector<std::vector<features::ViewFeatures>> views);

    // What the agent derives from its instances (Method::SaveCaches, and the distance scales
    // when colour or the unknown threshold is on), brought up to date and saved apart from
    // Save's state, so that LoadWithoutFeatures recomputes nothing.
    void SaveCaches(ByteWriter& out) const;
    // Restores an agent from Save's state and the SaveCaches written with it, without the
    // instances' features: counts[c] instances of category c, in the order of Categories().
    // The agent recognizes and answers every const query but method().Instance; a teach
    // throws representation::FeaturesNotAttached (before changing anything) unless the
    // categories FeaturesNeededToTeach names have their features attached, every other change
    // until AttachFeatures gives it all of them. nullopt when its method cannot recognize without
    // them (race): use Load.
    static std::optional<Agent> LoadWithoutFeatures(ByteReader& state, ByteReader& caches,
                                                    std::span<const int> counts);
    // The same with the caches given when they are first needed, once the state is decoded
    // (representation::CachesSource): a memory reads them on a second core meanwhile.
    static std::optional<Agent> LoadWithoutFeatures(ByteReader& state,
                                                    const representation::CachesSource& caches,
                                                    std::span<const int> counts);
    // The instances' features, views[c][i] in Load's order. FeaturesNotAttached when the agent
    // has them already; InvalidArgument for features of other instances.
    void AttachFeatures(std::vector<std::vector<features::ViewFeatures>> views);
    // False for an agent restored by LoadWithoutFeatures until AttachFeatures.
    bool HasFeatures() const;
    // The categories (indices in Categories()) whose instances' features Teach(category, ...)
    // or Correct(.., category) reads: an agent restored without features can learn once these
    // are attached (AttachFeatures(c, ...)), and throws FeaturesNotAttached before changing
    // anything otherwise. Empty for bow, lda and esf (and for the channels' scales, which
    // compare stored representations), the category for hybrid with the bag-of-words half or
    // most-probable topics, every category while stored generic histograms must be recomputed
    // from spin images (generic, hybrid: the topics move with every change).
    std::vector<int> FeaturesNeededToTeach(const std::string& category) const;
    // The features of category c's instances restored without them (views[i] for instance i),
    // for an agent restored by LoadWithoutFeatures; FeaturesNotAttached when it has them.
    void AttachFeatures(int category, std::vector<features::ViewFeatures> views);
    bool HasFeatures(int category) const;
    // The threads recognition and the recomputation after a change use: kParamsThreads (the
    // default) the parameters' `threads`, kEveryCore every core (core/parallel.h). Not saved;
    // no result depends on it (representation::Method::SetThreads).
    void SetThreads(int threads);

  private:
    friend struct detail::AgentProbe;
    struct State;
    explicit Agent(std::unique_ptr<State> state);
    static std::unique_ptr<State> ReadState(ByteReader& in, std::span<const int> counts);
    std::unique_ptr<State> state_;
};

}  // namespace oe3d::learning
