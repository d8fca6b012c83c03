// The one interface behind which the paper's representation and each baseline sit.
//
// A Method holds the stored instances of every known category (their spin images, which it
// keeps so that representations can be recomputed when topics or dictionaries change, as the
// paper does) and whatever it learns from them. Categories are dense indices 0..n-1; the
// agent (oe3d::learning) maps names to indices. Methods are built by name (CreateMethod), so
// evaluation, memory and the command line never change when a method is added.
//
// Methods (names as the command line uses them):
//   bow        Kasaei et al. 2018: normalised histogram of nearest shared words
//   lda        open-ended LDA (smoothed LDA, Blei et al. 2003, made incremental): topic proportions
//   local-lda  Kasaei et al. 2016: one LDA per category over the shared words
//   generic    the paper's Generic Rep.: incremental LDA (Canini et al. 2009) topics turned into
//              spin-image-like vectors, histogram of nearest topic vectors
//   hybrid     the paper's method: generic histogram + category-specific dictionary histogram
//   race       Oliveira et al. 2016: the object is its set of spin images
//
// Threading: const member functions may be called from many threads at once; a non-const
// call must not overlap any other call (the agent enforces one writer, many readers).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/core/types.h"

namespace oe3d::representation {

enum class DistanceKind { kChiSquared, kJensenShannon, kEuclidean, kManhattan };
enum class TopicAssignment {
    kNearestTopicVector,  // the paper: each spin image goes to its nearest topic vector z_k
    kMostProbableTopic,   // each spin image's word goes to argmax_k phi[w][k]
};
// local-lda: how a target and a stored instance, both described by a category's own topic
// model, are compared (docs/methods.md says why the default is not the 2016 paper's).
enum class LocalLdaSpace {
    kTopicVectors,  // histograms of nearest topic vectors z^c_k: the paper's generic rule
                    // (eq. 2) applied to each category's topics
    kProportions,   // theta^c (Kasaei et al. 2016): with alpha = 1 and K = 70 over ~77 tokens
                    // a view's theta is mostly prior, and the 20 models' distances not comparable
    kWords,         // theta^c phi^c: the word distribution the category's topics reconstruct
};
enum class DictionaryUpdate {
    kRecluster,   // re-run k-means on all of the category's features, seeded by the old words
    kSequential,  // MacQueen's sequential k-means update with the new view's features
};

// Every parameter of every method; each method reads the fields it uses. Defaults are the
// paper's (alpha 1.0, beta 0.1, G 50, V 90, K 70, V^c 70).
struct MethodParams {
    std::string method = "hybrid";
    int shared_words = 90;           // V
    int topics = 70;                 // K
    int specific_words = 70;         // V^c
    double alpha = 1.0;              // symmetric Dirichlet prior on topic proportions
    double beta = 0.1;               // symmetric Dirichlet prior on topic-word distributions
    int gibbs_iterations = 50;       // G
    int rejuvenation_tokens = 2000;  // incremental LDA: earlier tokens re-sampled per new object
    double specific_weight = 0.5;    // hybrid: weight of the category-specific half (generic: 1-w)
    TopicAssignment topic_assignment = TopicAssignment::kNearestTopicVector;
    DictionaryUpdate dictionary_update = DictionaryUpdate::kRecluster;
    DistanceKind distance = DistanceKind::kChiSquared;
    int kmeans_iterations = 100;
    std::uint64_t seed = 1;
    int threads = 1;  // 0 = every core
    // hybrid (an addition to the paper, 1 = the paper): each spin image votes 1/m for each of
    // its m nearest category-specific words, which smooths the sparse specific histograms.
    int specific_neighbours = 1;
    // hybrid (an addition to the paper, false = the paper): the shared half is the bag of shared
    // words (bow) instead of the generic topic histogram; no topics are learned then.
    bool bow_shared_half = false;
    // local-lda: where the target and the category's instances are compared (see LocalLdaSpace).
    LocalLdaSpace local_space = LocalLdaSpace::kTopicVectors;

    // Throws InvalidArgument naming the field when a value cannot work.
    void Validate() const;
    // Every field as (name, text value), in a fixed order: recorded in memories and results.
    std::vector<std::pair<std::string, std::string>> Fields() const;
    // Sets one field from its text form (the names Fields() uses, e.g. "specific_words",
    // "topic_assignment" = "nearest-topic"|"most-probable"); InvalidArgument if unknown.
    void Set(std::string_view name, std::string_view value);
    // What a saved record of Fields() is read onto: the defaults, except that a field added
    // after records were first written takes the value that applied before it existed, so an
    // old memory answers as it did (local_space: proportions).
    static MethodParams RecordBase();
};

class Method {
  public:
    virtual ~Method() = default;

    virtual std::string_view name() const = 0;

    // Stores each view as a new instance of `category` and updates what the method learns from
    // them. category == NumCategories() creates a new category (its dictionary, for hybrid, is
    // made by k-means on these views); an existing category is updated incrementally.
    // Dim: views[i] is (keypoints, bins).
    virtual void AddInstances(int category, std::span<const FeatureMatrix> views) = 0;
    // Removes category `category`; later categories move down by one index.
    virtual void RemoveCategory(int category) = 0;
    // Re-learns the shared topics from every stored instance (the paper's "update topics");
    // a no-op for methods without shared topics.
    virtual void UpdateTopics() = 0;

    virtual int NumCategories() const = 0;
    virtual int NumInstances(int category) const = 0;
    // Dim: (keypoints, bins) — the spin images stored for instance i of category c.
    virtual const FeatureMatrix& InstanceFeatures(int category, int instance) const = 0;

    // result[c][i] = distance from `target` to stored instance i of category c, with the target
    // described as the method compares it with category c.
    virtual std::vector<std::vector<double>> Distances(const FeatureMatrix& target) const = 0;

    // Saves everything the method has learned except the instances' spin images, which the
    // caller stores itself and hands back to Load in the same order (category, instance).
    virtual void Save(ByteWriter& out) const = 0;
    virtual void Load(ByteReader& in, std::vector<std::vector<FeatureMatrix>> instances) = 0;

    // What the method derives from the stored spin images (each instance's words and stored
    // representation, topic vectors), brought up to date and saved apart from Save's state, so
    // that restoring the method recomputes nothing. Race derives nothing and writes nothing.
    virtual void SaveCaches(ByteWriter& /*out*/) const {}
    // Restores the method from Save's state and the SaveCaches written with it, without the
    // instances' spin images: `counts[c]` is the number of instances of category c. The method
    // then answers Distances and every const call but InstanceFeatures; InstanceFeatures and
    // every change throw std::logic_error until AttachFeatures gives it the spin images.
    // Returns false when the method cannot recognize without them (race): use Load.
    virtual bool LoadWithoutFeatures(ByteReader& /*state*/, ByteReader& /*caches*/,
                                     std::span<const int> /*counts*/) {
        return false;
    }
    // The spin images of a method restored by LoadWithoutFeatures, in Load's order.
    virtual void AttachFeatures(std::vector<std::vector<FeatureMatrix>> /*instances*/) {
        throw std::logic_error("method: AttachFeatures without LoadWithoutFeatures");
    }
    // False between LoadWithoutFeatures and AttachFeatures.
    virtual bool HasSpinImages() const { return true; }
};

// Every method name CreateMethod accepts.
std::vector<std::string> MethodNames();

// True when `method` needs a shared dictionary (and so a pool) to be created.
bool NeedsPool(std::string_view method);

// Builds params.method. `pool` is the spin images of the pool views (75% of the training data
// in the paper), from which the shared dictionary is clustered; unused by race.
// Throws InvalidArgument for an unknown method or bad params, InvalidInput for a pool with
// fewer spin images than shared words.
std::unique_ptr<Method> CreateMethod(const MethodParams& params, const FeatureMatrix& pool);

// An empty method of the given params, ready for Load (no k-means is run).
std::unique_ptr<Method> CreateEmptyMethod(const MethodParams& params);

}  // namespace oe3d::representation
