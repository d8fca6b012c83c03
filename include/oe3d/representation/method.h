// The one interface behind which the paper's representation and each baseline sit.
//
// A Method holds the stored instances of every known category (their features, which it keeps
// so that representations can be recomputed when topics or dictionaries change, as the paper
// does) and whatever it learns from them. Categories are dense indices 0..n-1; the agent
// (oe3d::learning) maps names to indices. Methods are built by name (CreateMethod), so
// evaluation, memory and the command line never change when a method is added: each method is
// one file in src/representation/ and one row of the factory table in method.cpp
// (docs/methods.md, "Adding a method").
//
// Methods (names as the command line uses them):
//   bow        Kasaei et al. 2018: normalised histogram of nearest shared words
//   lda        open-ended LDA (smoothed LDA, Blei et al. 2003, made incremental): topic proportions
//   local-lda  Kasaei et al. 2016: one LDA per category over the shared words
//   generic    the paper's Generic Rep.: incremental LDA (Canini et al. 2009) topics turned into
//              spin-image-like vectors, histogram of nearest topic vectors
//   hybrid     the paper's method: generic histogram + category-specific dictionary histogram
//   race       Oliveira et al. 2016: the object is its set of spin images
//   esf        Wohlkinger and Vincze 2011: the view's global ESF histogram (features/esf.h),
//              chi-squared, nearest instance (issue 12; reads ViewFeatures::esf, not spin images)
//
// Threading: const member functions may be called from many threads at once; a non-const
// call must not overlap any other call (the agent enforces one writer, many readers).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "oe3d/core/bytes.h"
#include "oe3d/core/error.h"
#include "oe3d/core/parallel.h"
#include "oe3d/core/types.h"
#include "oe3d/dictionary/incremental_kmeans.h"
#include "oe3d/features/features.h"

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
// hybrid: how a category-specific dictionary takes in a new view (recluster, sequential,
// summary, bounded: dictionary/incremental_kmeans.h).
using DictionaryUpdate = dictionary::UpdateRule;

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
    // hybrid: bounded is recluster (the paper's re-clustering) at a cost per teach that stops
    // growing with the category (docs/methods.md: the same answers on restaurant20).
    DictionaryUpdate dictionary_update = DictionaryUpdate::kBounded;
    // hybrid, dictionary_update = bounded: the most features (spin images) a category may have
    // for a later view to re-cluster them all (4,000: about 50 views).
    std::int64_t recluster_features = 4000;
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

// The reader of a method's (or an agent's) caches, for LoadWithoutFeatures to call when it
// first needs them; it returns the same reader every time.
using CachesSource = std::function<ByteReader&()>;

// Thrown when a method (or an agent) restored by LoadWithoutFeatures is asked for what needs
// its instances' features (a change, Instance) before AttachFeatures, and by AttachFeatures when
// the features are there already. A misuse of the API, not of the data.
class FeaturesNotAttached : public Error {
  public:
    using Error::Error;
};

// The base of every method. It owns the stored instances (their ViewFeatures, which it keeps so
// that representations can be recomputed when topics or dictionaries change, as the paper does)
// and the restore-without-features protocol; each method implements the protected hooks.
class Method {
  public:
    virtual ~Method() = default;
    Method(const Method&) = delete;
    Method& operator=(const Method&) = delete;

    std::string_view name() const { return params_.method; }
    const MethodParams& params() const { return params_; }
    // The threads that recognition and the recomputation of stored representations use
    // (core/parallel.h): kParamsThreads (the default) params().threads, kEveryCore every core.
    // Not saved, and no result depends on it (the work is split by category or instance, each
    // written alone): a memory sets it for the machine it runs on (memory::Memory::SetThreads).
    void SetThreads(int threads) { threads_ = threads; }
    int Threads() const { return threads_ == kParamsThreads ? params_.threads : threads_; }

    // Stores each view as a new instance of `category` and updates what the method learns from
    // them. category == NumCategories() creates a new category (its dictionary, for hybrid, is
    // made by k-means on these views); an existing category is updated incrementally. The
    // method reads the view's fields it uses (spin_images, or esf for esf).
    // InvalidArgument for a category out of 0..NumCategories() or no views; InvalidInput for a
    // view whose features do not fit (width, not finite, no ESF for esf).
    void AddInstances(int category, std::span<const features::ViewFeatures> views);
    // Removes category `category`; later categories move down by one index.
    void RemoveCategory(int category);
    // Re-learns the shared topics from every stored instance (the paper's "update topics");
    // a no-op for methods without topics.
    void UpdateTopics();

    int NumCategories() const { return static_cast<int>(instances_.size()); }
    int NumInstances(int category) const;
    // The features stored for instance i of category c, as taught.
    const features::ViewFeatures& Instance(int category, int instance) const;

    // result[c][i] = distance from `target` to stored instance i of category c, with the target
    // described as the method compares it with category c.
    std::vector<std::vector<double>> Distances(const features::ViewFeatures& target) const {
        return Compare(target);
    }

    // Saves everything the method has learned except the instances' features, which the caller
    // stores itself and hands back to Load in the same order (category, instance).
    void Save(ByteWriter& out) const { SaveState(out); }
    void Load(ByteReader& in, std::vector<std::vector<features::ViewFeatures>> instances);

    // What the method derives from the stored features (each instance's words and stored
    // representation, topic vectors), brought up to date and saved apart from Save's state, so
    // that restoring the method recomputes nothing. Race derives nothing and writes nothing.
    void SaveCaches(ByteWriter& out) const { SaveDerived(out); }
    // Restores the method from Save's state and the SaveCaches written with it, without the
    // instances' features: `counts[c]` is the number of instances of category c. The method
    // then answers Distances and every const call but Instance; Instance and every change throw
    // FeaturesNotAttached until AttachFeatures gives it the features. Returns false (and
    // changes nothing) when the method cannot recognize without them (race): use Load.
    bool LoadWithoutFeatures(ByteReader& state, ByteReader& caches, std::span<const int> counts);
    // The same with the caches given when the method first needs them, after it has decoded its
    // state: the caller may still be reading them meanwhile (a memory reads the caches on a
    // second core while the state is decoded).
    bool LoadWithoutFeatures(ByteReader& state, const CachesSource& caches,
                             std::span<const int> counts);
    // The features of a method restored by LoadWithoutFeatures, in Load's order: instances[c]
    // holds every instance of category c (also those added since, whose features the method
    // has). FeaturesNotAttached when it has them all already; InvalidArgument for features of
    // other instances than the restored state's.
    void AttachFeatures(std::vector<std::vector<features::ViewFeatures>> instances);
    // The features of the instances of one category restored without them (`views` holds
    // those restored instances, in order). FeaturesNotAttached when it has them already.
    void AttachFeatures(int category, std::vector<features::ViewFeatures> views);
    // False between LoadWithoutFeatures and AttachFeatures (of every category).
    bool HasFeatures() const;
    // False while some instance of `category` was restored without its features.
    bool HasFeatures(int category) const;

    // The categories whose stored instances' features AddInstances(category, ...) reads (to
    // recompute their representations or re-learn a category model from them); category ==
    // NumCategories() is a new category. A method restored without features can learn once
    // these categories are attached; AddInstances throws FeaturesNotAttached otherwise.
    // (bow, lda, race, esf: none; hybrid: the category, and every category while its generic
    // half assigns spin images to topic vectors, which move with every change of topics.)
    std::vector<int> FeaturesNeededToAdd(int category) const;
    // d(i -> j) for each (i, j) in `pairs` of instances of `category`: bit for bit
    // Distances(Instance(category, i))[category][j]. Reads no features when
    // PairDistancesNeedFeatures() is false (the stored representations are compared: bow,
    // generic, hybrid, esf); else FeaturesNotAttached unless the category has them.
    std::vector<double> PairDistances(int category,
                                      std::span<const std::pair<int, int>> pairs) const;
    bool PairDistancesNeedFeatures() const { return !ComparesStored(); }
    // True when AddInstances(c, ...) and RemoveCategory(c) leave every other category's stored
    // representations, and so its PairDistances, as they were: bow, esf, race, hybrid with the
    // bag of shared words as its shared half. False where the change moves something shared
    // (topics) or every category's model (local-lda's sweeps): the agent then recomputes every
    // category's within-category distances after a change, not only the changed category's.
    bool ChangesOnlyItsCategory() const { return LearnsLocally(); }

  protected:
    explicit Method(const MethodParams& params) : params_(params) {}

    // Every stored instance: instances()[c][i]. Between LoadWithoutFeatures and AttachFeatures
    // they are default ViewFeatures (the counts are right).
    const std::vector<std::vector<features::ViewFeatures>>& instances() const { return instances_; }

    // AddInstances, after the category and the views' count were checked and before the views
    // are stored (instances()[category] holds the earlier ones; category == NumCategories() is
    // a new category). Must check the views and throw before changing anything.
    virtual void Learn(int category, std::span<const features::ViewFeatures> views) = 0;
    // RemoveCategory, after the index was checked and before the instances are erased.
    virtual void Unlearn(int category) = 0;
    // UpdateTopics.
    virtual void Relearn() {}
    virtual std::vector<std::vector<double>> Compare(
        const features::ViewFeatures& target) const = 0;
    virtual void SaveState(ByteWriter& out) const = 0;
    // Load: instances() hold the given features; reads SaveState's bytes, derives the rest.
    virtual void LoadState(ByteReader& in) = 0;
    virtual void SaveDerived(ByteWriter& /*out*/) const {}
    // LoadWithoutFeatures: reads SaveState's and SaveDerived's bytes for categories of counts[c]
    // instances; false when the method needs the features to recognize.
    // `caches` is called once the state is read, and at most once.
    virtual bool LoadDerived(ByteReader& /*state*/, const CachesSource& /*caches*/,
                             std::span<const int> /*counts*/) {
        return false;
    }
    // AttachFeatures: true when `view` fits what LoadDerived restored (e.g. its width).
    virtual bool Fits(const features::ViewFeatures& /*view*/) const { return true; }
    // FeaturesNeededToAdd (after the category was checked); default: every category.
    virtual std::vector<int> ReadsToLearn(int category) const;
    // True when a stored instance is compared as a target described the same way would be, so
    // that StoredPairDistances gives Distances' values from the stored representations alone.
    virtual bool ComparesStored() const { return false; }
    // ChangesOnlyItsCategory.
    virtual bool LearnsLocally() const { return false; }
    // out[p] = d(pairs[p].first -> pairs[p].second) within `category`, from what is stored.
    virtual void StoredPairDistances(int /*category*/,
                                     std::span<const std::pair<int, int>> /*pairs*/,
                                     std::span<double> /*out*/) const {}

  private:
    void RequireFeatures(const char* call) const;

    MethodParams params_;
    int threads_ = kParamsThreads;
    // Checks that `category` has every feature; FeaturesNotAttached naming `call` if not.
    void RequireFeatures(int category, const char* call) const;

    std::vector<std::vector<features::ViewFeatures>> instances_;
    // Per category: how many of its first instances were restored without their features
    // (LoadWithoutFeatures until AttachFeatures); 0 = it has them all.
    std::vector<int> missing_;
};

// Every method name CreateMethod accepts, in the factory's order.
std::vector<std::string> MethodNames();

// True when `method` needs a shared dictionary (and so a pool) to be created.
// InvalidArgument for an unknown method name.
bool NeedsPool(std::string_view method);

// True when `method` reads ViewFeatures::esf (the features must be extracted with
// FeatureParams::esf on). InvalidArgument for an unknown method name.
bool ReadsEsf(std::string_view method);

// True when `method` reads MethodParams field `field` (a name of MethodParams::Fields()), so a
// value given for it changes what the method does. "method" and "threads" are read by
// every method. InvalidArgument for an unknown method or field name.
bool UsesParameter(std::string_view method, std::string_view field);

// The methods that read `field`, in MethodNames() order (every method for a field they all
// read). InvalidArgument for an unknown field name.
std::vector<std::string> MethodsUsing(std::string_view field);

// Builds params.method. `pool` is the spin images of the pool views (75% of the training data
// in the paper), from which the shared dictionary is clustered; unused by the methods that do
// not NeedsPool (race, esf). Throws InvalidArgument for an unknown method or bad params,
// InvalidInput for a pool with fewer spin images than shared words.
std::unique_ptr<Method> CreateMethod(const MethodParams& params, const FeatureMatrix& pool);

// An empty method of the given params, ready for Load (no k-means is run).
std::unique_ptr<Method> CreateEmptyMethod(const MethodParams& params);

// The spin images of `views` (of views[indices], when indices are given) stacked into one pool
// for CreateMethod, in order. Dim: (sum of their keypoints, bins). InvalidInput when their
// widths differ.
FeatureMatrix StackPool(std::span<const features::ViewFeatures> views,
                        std::span<const std::size_t> indices = {});

}  // namespace oe3d::representation
