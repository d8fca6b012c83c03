#include "oe3d/representation/method.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include "../../src/representation/methods.h"
#include "../../src/representation/persistence.h"
#include "../../src/representation/stored_representations.h"
#include "oe3d/core/bytes.h"
#include "oe3d/core/error.h"
#include "oe3d/dictionary/incremental_kmeans.h"
#include "oe3d/dictionary/kmeans.h"
#include "oe3d/representation/distance.h"
#include "oe3d/topics/lda.h"
#include "synthetic_data.h"

namespace oe3d::representation {
namespace {

using features::ViewFeatures;
using oe3d::testing::AsView;
using oe3d::testing::AsViews;
using oe3d::testing::SyntheticCategories;

constexpr int kRows = 30;  // spin images per synthetic view

// Small but complete settings, so each test runs in milliseconds.
MethodParams SmallParams(const std::string& method) {
    MethodParams params;
    params.method = method;
    params.shared_words = 20;
    params.topics = 8;
    params.specific_words = 10;
    params.gibbs_iterations = 20;
    params.rejuvenation_tokens = 200;
    params.kmeans_iterations = 30;
    params.seed = 11;
    return params;
}

using Distances = std::vector<std::vector<double>>;

int Nearest(const Distances& d) {
    int best = -1;
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < d.size(); ++c) {
        for (double v : d[c]) {
            if (v < best_distance) {
                best_distance = v;
                best = static_cast<int>(c);
            }
        }
    }
    return best;
}

class EveryMethodTest : public ::testing::TestWithParam<std::string> {
  protected:
    EveryMethodTest() : data_(3, 4, 5), pool_(data_.Pool(6, kRows)) {
        for (int c = 0; c < 3; ++c) {
            first_.push_back(AsViews(data_.Views(c, 3, kRows)));
            later_.push_back(AsViews(data_.Views(c, 2, kRows)));
            test_.push_back(AsViews(data_.Views(c, 4, kRows)));
        }
    }

    std::unique_ptr<Method> Build(const MethodParams& params) {
        auto method = CreateMethod(params, pool_);
        for (int c = 0; c < 3; ++c) method->AddInstances(c, first_[c]);
        return method;
    }

    static void AddLater(Method& method, const std::vector<std::vector<ViewFeatures>>& later) {
        for (int c = 0; c < 3; ++c) {
            for (const auto& view : later[c]) method.AddInstances(c, {&view, 1});
        }
    }

    SyntheticCategories data_;
    FeatureMatrix pool_;
    std::vector<std::vector<ViewFeatures>> first_, later_, test_;
};

TEST_P(EveryMethodTest, RecognisesClearlyDifferentCategories) {
    auto method = Build(SmallParams(GetParam()));
    EXPECT_EQ(method->name(), GetParam());
    ASSERT_EQ(method->NumCategories(), 3);
    EXPECT_EQ(method->NumInstances(1), 3);
    int correct = 0;
    for (int c = 0; c < 3; ++c) {
        for (const auto& view : test_[c]) {
            const auto d = method->Distances(view);
            ASSERT_EQ(d.size(), 3u);
            ASSERT_EQ(d[c].size(), 3u);
            for (const auto& row : d) {
                for (double v : row) EXPECT_TRUE(std::isfinite(v) && v >= 0.0);
            }
            correct += Nearest(d) == c ? 1 : 0;
        }
    }
    EXPECT_GE(correct, 11) << "of 12";
}

TEST_P(EveryMethodTest, SameSeedGivesBitIdenticalDistancesAndThreadsDoNotMatter) {
    auto params = SmallParams(GetParam());
    auto a = Build(params);
    auto b = Build(params);
    params.threads = 2;
    auto c = Build(params);
    AddLater(*a, later_);
    AddLater(*b, later_);
    AddLater(*c, later_);
    for (const auto& view : test_[0]) {
        const auto da = a->Distances(view);
        EXPECT_EQ(da, b->Distances(view));
        EXPECT_EQ(da, c->Distances(view));
    }
}

TEST_P(EveryMethodTest, LazyRecomputationEqualsEager) {
    auto params = SmallParams(GetParam());
    auto lazy = Build(params);
    auto eager = Build(params);
    AddLater(*lazy, later_);
    // The eager one recomputes after every change.
    for (int c = 0; c < 3; ++c) {
        for (const auto& view : later_[c]) {
            eager->AddInstances(c, {&view, 1});
            (void)eager->Distances(test_[0][0]);
        }
    }
    lazy->UpdateTopics();
    (void)eager->Distances(test_[1][0]);
    eager->UpdateTopics();
    for (const auto& view : test_[2]) EXPECT_EQ(lazy->Distances(view), eager->Distances(view));
}

TEST_P(EveryMethodTest, SaveLoadIsExactAndContinuesIdentically) {
    auto params = SmallParams(GetParam());
    auto method = Build(params);
    (void)method->Distances(test_[0][0]);
    ByteWriter out;
    method->Save(out);
    std::vector<std::vector<ViewFeatures>> instances(3);
    for (int c = 0; c < 3; ++c) {
        for (int i = 0; i < method->NumInstances(c); ++i) {
            instances[c].push_back(method->Instance(c, i));
        }
    }
    auto loaded = CreateEmptyMethod(params);
    ByteReader in(out.bytes(), "test method");
    loaded->Load(in, instances);
    EXPECT_TRUE(in.AtEnd());
    for (const auto& view : test_[1]) EXPECT_EQ(method->Distances(view), loaded->Distances(view));
    AddLater(*method, later_);
    AddLater(*loaded, later_);
    method->UpdateTopics();
    loaded->UpdateTopics();
    for (const auto& view : test_[2]) EXPECT_EQ(method->Distances(view), loaded->Distances(view));

    // A truncated state is a FormatError, never a crash.
    std::vector<std::uint8_t> truncated(out.bytes().begin(),
                                        out.bytes().begin() + out.bytes().size() / 2);
    ByteReader short_in(truncated, "truncated");
    auto empty = CreateEmptyMethod(params);
    EXPECT_THROW(empty->Load(short_in, instances), FormatError);
}

TEST_P(EveryMethodTest, RemoveCategoryMovesLaterCategoriesDown) {
    auto params = SmallParams(GetParam());
    auto method = Build(params);
    const auto before = method->Distances(test_[2][0]);
    method->RemoveCategory(1);
    ASSERT_EQ(method->NumCategories(), 2);
    const auto after = method->Distances(test_[2][0]);
    ASSERT_EQ(after.size(), 2u);
    if (GetParam() == "race" || GetParam() == "bow" || GetParam() == "local-lda" ||
        GetParam() == "esf") {
        // Nothing shared changes: the remaining distances are the same.
        EXPECT_EQ(after[0], before[0]);
        EXPECT_EQ(after[1], before[2]);
    }
    EXPECT_EQ(Nearest(after), 1);
    EXPECT_THROW(method->RemoveCategory(2), InvalidArgument);
}

TEST_P(EveryMethodTest, BadCallsThrow) {
    auto method = Build(SmallParams(GetParam()));
    EXPECT_THROW(method->AddInstances(5, first_[0]), InvalidArgument);
    EXPECT_THROW(method->AddInstances(0, {}), InvalidArgument);
    ViewFeatures wrong = AsView(FeatureMatrix::Constant(4, 7, 0.1f));
    if (GetParam() == "esf") wrong.esf = Vector::Constant(7, 1.0f / 7.0f);  // what esf reads
    EXPECT_THROW(method->AddInstances(0, {&wrong, 1}), InvalidInput);
    EXPECT_THROW((void)method->Distances(wrong), InvalidInput);
    EXPECT_THROW((void)method->Instance(0, 99), InvalidArgument);
    // A view without spin images is allowed and gives finite distances.
    const ViewFeatures none = AsView(FeatureMatrix(0, oe3d::testing::kSyntheticBins));
    method->AddInstances(0, {&none, 1});
    for (const auto& row : method->Distances(none)) {
        for (double v : row) EXPECT_FALSE(std::isnan(v));
    }
}

INSTANTIATE_TEST_SUITE_P(Methods, EveryMethodTest, ::testing::ValuesIn(MethodNames()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                             std::string name = param_info.param;
                             std::replace(name.begin(), name.end(), '-', '_');
                             return name;
                         });

TEST(RaceTest, MatchesABruteForceSetDistance) {
    SyntheticCategories data(2, 3, 9);
    auto method = CreateMethod(SmallParams("race"), FeatureMatrix());
    method->AddInstances(0, AsViews(data.Views(0, 3, 12)));
    method->AddInstances(1, AsViews(data.Views(1, 2, 17)));
    const FeatureMatrix target = data.View(0, 9);
    const auto d = method->Distances(AsView(target));
    for (int c = 0; c < 2; ++c) {
        for (int i = 0; i < method->NumInstances(c); ++i) {
            const auto& object = method->Instance(c, i).spin_images;
            double sum = 0.0;
            for (int r = 0; r < target.rows(); ++r) {
                double best = std::numeric_limits<double>::infinity();
                for (int o = 0; o < object.rows(); ++o) {
                    double s = 0.0;
                    for (int b = 0; b < target.cols(); ++b) {
                        const double diff = double(target(r, b)) - double(object(o, b));
                        s += diff * diff;
                    }
                    best = std::min(best, s);
                }
                sum += best;
            }
            EXPECT_NEAR(d[c][i], sum / double(target.rows()), 1e-6);
        }
    }
}

TEST(BowTest, DistanceIsChiSquaredOfWordHistograms) {
    SyntheticCategories data(2, 3, 4);
    const FeatureMatrix pool = data.Pool(5, kRows);
    auto params = SmallParams("bow");
    auto method = CreateMethod(params, pool);
    method->AddInstances(0, AsViews(data.Views(0, 2, kRows)));
    dictionary::KMeansParams kmeans;
    kmeans.clusters = params.shared_words;
    kmeans.max_iterations = params.kmeans_iterations;
    kmeans.seed = params.seed;
    const FeatureMatrix words = dictionary::KMeans(pool, kmeans).centres;
    const FeatureMatrix target = data.View(1, kRows);
    const Vector t = dictionary::WordHistogram(words, target);
    const auto d = method->Distances(AsView(target));
    for (int i = 0; i < 2; ++i) {
        const Vector s = dictionary::WordHistogram(words, method->Instance(0, i).spin_images);
        EXPECT_DOUBLE_EQ(d[0][i], ChiSquared({t.data(), std::size_t(t.size())},
                                             {s.data(), std::size_t(s.size())}));
    }
}

TEST(HybridTest, DistanceIsTheWeightedSumOfItsHalves) {
    SyntheticCategories data(2, 3, 21);
    const FeatureMatrix pool = data.Pool(5, kRows);
    auto build = [&](const std::string& name, double w) {
        SyntheticCategories views(2, 3, 21);
        (void)views.Pool(5, kRows);
        auto params = SmallParams(name);
        params.specific_weight = w;
        auto method = CreateMethod(params, pool);
        for (int c = 0; c < 2; ++c) method->AddInstances(c, AsViews(views.Views(c, 3, kRows)));
        return method;
    };
    auto generic = build("generic", 0.5);
    auto only_generic = build("hybrid", 0.0);
    auto only_specific = build("hybrid", 1.0);
    auto half = build("hybrid", 0.5);
    auto quarter = build("hybrid", 0.25);
    const ViewFeatures target = AsView(data.View(1, kRows));
    const auto g = generic->Distances(target);
    const auto h0 = only_generic->Distances(target);
    const auto h1 = only_specific->Distances(target);
    const auto h5 = half->Distances(target);
    const auto h25 = quarter->Distances(target);
    for (int c = 0; c < 2; ++c) {
        for (int i = 0; i < 3; ++i) {
            EXPECT_NEAR(h0[c][i], g[c][i], 1e-7);
            EXPECT_NEAR(h5[c][i], 0.5 * h0[c][i] + 0.5 * h1[c][i], 1e-6);
            EXPECT_NEAR(h25[c][i], 0.75 * h0[c][i] + 0.25 * h1[c][i], 1e-6);
        }
    }
}

void AddOne(Method& method, const FeatureMatrix& spins) {
    const ViewFeatures view = AsView(spins);
    method.AddInstances(0, {&view, 1});
}

TEST(HybridTest, CategoryDictionariesGrowPerTheRules) {
    SyntheticCategories data(2, 3, 8);
    const FeatureMatrix pool = data.Pool(5, kRows);
    for (auto update : {DictionaryUpdate::kRecluster, DictionaryUpdate::kSequential,
                        DictionaryUpdate::kSummary, DictionaryUpdate::kBounded}) {
        auto params = SmallParams("hybrid");
        params.specific_words = 10;
        params.dictionary_update = update;
        auto method = CreateMethod(params, pool);
        // 6 features: k = min(V^c, features) = 6 words.
        AddOne(*method, data.View(0, 6));
        EXPECT_EQ(detail::SpecificWords(*method, 0), 6);
        // 3 more features: grows to 9; then capped at V^c = 10.
        AddOne(*method, data.View(0, 3));
        EXPECT_EQ(detail::SpecificWords(*method, 0), 9);
        AddOne(*method, data.View(0, 20));
        EXPECT_EQ(detail::SpecificWords(*method, 0), 10);
        // A new category taught with many views: V^c words at once.
        method->AddInstances(1, AsViews(data.Views(1, 2, kRows)));
        EXPECT_EQ(detail::SpecificWords(*method, 1), 10);
        EXPECT_EQ(detail::SpecificWords(*method, 0), 10);
    }
}

// Each dictionary update rule, with views taught one at a time (so that dictionaries are
// updated, not only created): a saved and reloaded method answers and goes on learning exactly
// as the original; bounded is recluster below its budget and summary beyond it.
TEST(HybridTest, EveryDictionaryUpdateRuleSavesAndContinuesExactly) {
    SyntheticCategories data(2, 3, 12);
    const FeatureMatrix pool = data.Pool(5, kRows);
    std::vector<std::vector<ViewFeatures>> views(2);
    for (int c = 0; c < 2; ++c) views[c] = AsViews(data.Views(c, 7, kRows));
    const ViewFeatures target = AsView(data.View(0, kRows));
    auto teach = [&](Method& method, int first, int last) {
        for (int v = first; v < last; ++v) {
            for (int c = 0; c < 2; ++c) method.AddInstances(c, {&views[c][v], 1});
        }
    };
    std::map<std::string, Distances> answers;
    for (const char* rule : {"recluster", "sequential", "summary", "bounded", "bounded-spent"}) {
        auto params = SmallParams("hybrid");
        params.specific_words = 8;
        const bool spent = std::string(rule) == "bounded-spent";
        params.Set("dictionary_update", spent ? "bounded" : rule);
        if (spent) params.recluster_features = 1;
        auto method = CreateMethod(params, pool);
        teach(*method, 0, 4);
        ByteWriter out;
        method->Save(out);
        auto loaded = CreateEmptyMethod(params);
        ByteReader in(out.bytes(), rule);
        std::vector<std::vector<ViewFeatures>> taught(2);
        for (int c = 0; c < 2; ++c) taught[c].assign(views[c].begin(), views[c].begin() + 4);
        loaded->Load(in, taught);
        teach(*method, 4, 7);
        teach(*loaded, 4, 7);
        answers[rule] = method->Distances(target);
        EXPECT_EQ(answers[rule], loaded->Distances(target)) << rule;
        EXPECT_EQ(Nearest(answers[rule]), 0) << rule;
    }
    EXPECT_EQ(answers["bounded"], answers["recluster"]);  // 7 views of kRows: within 4,000
    EXPECT_EQ(answers["bounded-spent"], answers["summary"]);
    EXPECT_NE(answers["summary"], answers["recluster"]);
}

// The settings beyond the paper's defaults, each as (method, field, value).
TEST(MethodVariantsTest, RecogniseAndReloadExactly) {
    const std::vector<std::array<const char*, 3>> variants = {
        {"hybrid", "bow_shared_half", "true"},         {"hybrid", "specific_neighbours", "3"},
        {"local-lda", "local_space", "topic-vectors"}, {"local-lda", "specific_neighbours", "3"},
        {"local-lda", "local_space", "words"},         {"local-lda", "local_space", "proportions"},
    };
    SyntheticCategories data(3, 4, 31);
    const FeatureMatrix pool = data.Pool(5, kRows);
    std::vector<std::vector<ViewFeatures>> taught;
    for (int c = 0; c < 3; ++c) taught.push_back(AsViews(data.Views(c, 3, kRows)));
    std::vector<Distances> first_target;
    for (const auto& [method_name, field, value] : variants) {
        const std::string variant = std::string(method_name) + " " + field + "=" + value;
        auto params = SmallParams(method_name);
        params.Set(field, value);
        auto method = CreateMethod(params, pool);
        for (int c = 0; c < 3; ++c) method->AddInstances(c, taught[c]);
        ByteWriter out;
        method->Save(out);
        auto loaded = CreateEmptyMethod(params);
        ByteReader in(out.bytes(), "variant");
        loaded->Load(in, taught);
        for (int c = 0; c < 3; ++c) {
            const ViewFeatures target = AsView(data.View(c, kRows));
            const auto d = method->Distances(target);
            EXPECT_EQ(Nearest(d), c) << variant;
            EXPECT_EQ(d, loaded->Distances(target)) << variant;
            if (c == 0) first_target.push_back(d);
        }
    }
    // Each local-lda space is a different description, not the same one under another name.
    for (std::size_t a = 2; a < variants.size(); ++a) {
        for (std::size_t b = a + 1; b < variants.size(); ++b) {
            EXPECT_NE(first_target[a], first_target[b]) << a << " " << b;
        }
    }
}

TEST(MethodParamsTest, DefaultsAreThePapersAndValid) {
    MethodParams params;
    EXPECT_NO_THROW(params.Validate());
    EXPECT_EQ(params.shared_words, 90);
    EXPECT_EQ(params.topics, 70);
    EXPECT_EQ(params.specific_words, 70);
    EXPECT_EQ(params.gibbs_iterations, 50);
    EXPECT_EQ(params.alpha, 1.0);
    EXPECT_EQ(params.beta, 0.1);
}

TEST(MethodParamsTest, FieldsRoundTripThroughSet) {
    MethodParams params;
    params.method = "local-lda";
    params.alpha = 0.37;
    params.specific_weight = 0.1 + 0.2;  // not exactly representable in short decimal
    params.topic_assignment = TopicAssignment::kMostProbableTopic;
    params.dictionary_update = DictionaryUpdate::kSequential;
    params.distance = DistanceKind::kJensenShannon;
    params.local_space = LocalLdaSpace::kProportions;
    params.seed = 18446744073709551615ull;
    MethodParams copy;
    for (const auto& [name, value] : params.Fields()) copy.Set(name, value);
    EXPECT_EQ(copy.Fields(), params.Fields());
    EXPECT_EQ(copy.specific_weight, params.specific_weight);
    EXPECT_EQ(copy.seed, params.seed);
}

TEST(MethodParamsTest, ARecordWithoutLocalSpaceKeepsTheProportionsItWasWrittenWith) {
    MethodParams written;
    written.method = "local-lda";
    MethodParams old_record = MethodParams::RecordBase();
    MethodParams new_record = MethodParams::RecordBase();
    for (const auto& [name, value] : written.Fields()) {
        if (name != "local_space") old_record.Set(name, value);
        new_record.Set(name, value);
    }
    EXPECT_EQ(old_record.local_space, LocalLdaSpace::kProportions);
    EXPECT_EQ(new_record.Fields(), written.Fields());
    EXPECT_EQ(written.local_space, LocalLdaSpace::kTopicVectors);
}

TEST(MethodParamsTest, BadValuesAreInvalidArgument) {
    auto bad = [](const char* name, const char* value) {
        MethodParams params;
        try {
            params.Set(name, value);
        } catch (const InvalidArgument&) {
            return true;
        }
        try {
            params.Validate();
        } catch (const InvalidArgument&) {
            return true;
        }
        return false;
    };
    EXPECT_TRUE(bad("method", "svm"));
    EXPECT_TRUE(bad("shared_words", "0"));
    EXPECT_TRUE(bad("shared_words", "ten"));
    EXPECT_TRUE(bad("topics", "-3"));
    EXPECT_TRUE(bad("alpha", "0"));
    EXPECT_TRUE(bad("beta", "nan"));
    EXPECT_TRUE(bad("specific_weight", "1.5"));
    EXPECT_TRUE(bad("topic_assignment", "random"));
    EXPECT_TRUE(bad("dictionary_update", "never"));
    EXPECT_TRUE(bad("distance", "cosine"));
    EXPECT_TRUE(bad("threads", "-1"));
    EXPECT_TRUE(bad("no_such_field", "1"));
    EXPECT_TRUE(bad("seed", "12x"));
    EXPECT_TRUE(bad("specific_neighbours", "0"));
    EXPECT_TRUE(bad("bow_shared_half", "yes"));
    EXPECT_TRUE(bad("local_space", "theta"));
    EXPECT_FALSE(bad("specific_words", "40"));
}

TEST(FactoryTest, NamesPoolsAndErrors) {
    EXPECT_EQ(MethodNames(), (std::vector<std::string>{"bow", "lda", "local-lda", "generic",
                                                       "hybrid", "race", "esf"}));
    EXPECT_FALSE(NeedsPool("race"));
    EXPECT_FALSE(NeedsPool("esf"));
    EXPECT_TRUE(ReadsEsf("esf"));
    EXPECT_FALSE(ReadsEsf("hybrid"));
    EXPECT_TRUE(NeedsPool("hybrid"));
    // An unknown name is an error everywhere (it was read as hybrid once).
    EXPECT_THROW(NeedsPool("svm"), InvalidArgument);
    EXPECT_THROW(ReadsEsf("svm"), InvalidArgument);
    EXPECT_THROW(UsesParameter("svm", "topics"), InvalidArgument);
    EXPECT_THROW(UsesParameter("bow", "no_such_field"), InvalidArgument);
    EXPECT_THROW(MethodsUsing("no_such_field"), InvalidArgument);
    MethodParams params;
    params.method = "svm";
    EXPECT_THROW(CreateMethod(params, FeatureMatrix()), InvalidArgument);
    EXPECT_THROW(CreateEmptyMethod(params), InvalidArgument);
    params.method = "bow";
    EXPECT_THROW(CreateMethod(params, FeatureMatrix::Constant(10, 45, 0.1f)), InvalidInput);
    params.method = "race";
    EXPECT_NO_THROW(CreateMethod(params, FeatureMatrix()));
}

TEST(FactoryTest, WhichMethodsReadWhichParameters) {
    EXPECT_FALSE(UsesParameter("bow", "specific_neighbours"));
    EXPECT_TRUE(UsesParameter("hybrid", "specific_neighbours"));
    EXPECT_EQ(MethodsUsing("specific_neighbours"),
              (std::vector<std::string>{"local-lda", "hybrid"}));
    EXPECT_EQ(MethodsUsing("local_space"), std::vector<std::string>{"local-lda"});
    EXPECT_EQ(MethodsUsing("threads"), MethodNames());
    EXPECT_EQ(MethodsUsing("method"), MethodNames());
    for (const auto& method : MethodNames()) {
        for (const auto& [field, value] : MethodParams().Fields()) {
            const auto users = MethodsUsing(field);
            EXPECT_EQ(UsesParameter(method, field),
                      std::find(users.begin(), users.end(), method) != users.end());
        }
    }
}

// What UsesParameter calls ignored is ignored: every method, given another value of each
// parameter it ignores, gives the same distances bit for bit.
TEST(FactoryTest, AnIgnoredParameterChangesNothing) {
    const std::vector<std::pair<std::string, std::string>> other = {
        {"shared_words", "15"},
        {"topics", "6"},
        {"specific_words", "7"},
        {"alpha", "0.5"},
        {"beta", "0.05"},
        {"gibbs_iterations", "10"},
        {"rejuvenation_tokens", "50"},
        {"specific_weight", "0.3"},
        {"topic_assignment", "most-probable"},
        {"dictionary_update", "sequential"},
        {"recluster_features", "20"},
        {"distance", "jensen-shannon"},
        {"kmeans_iterations", "5"},
        {"seed", "99"},
        {"specific_neighbours", "3"},
        {"bow_shared_half", "true"},
        {"local_space", "words"},
    };
    // Every field but method and threads (read by all) has another value here.
    EXPECT_EQ(other.size() + 2, MethodParams().Fields().size());
    SyntheticCategories data(3, 4, 41);
    const FeatureMatrix pool = data.Pool(5, kRows);
    std::vector<std::vector<ViewFeatures>> taught;
    for (int c = 0; c < 3; ++c) taught.push_back(AsViews(data.Views(c, 3, kRows)));
    const ViewFeatures target = AsView(data.View(1, kRows));
    auto distances = [&](const MethodParams& params) {
        auto method = CreateMethod(params, pool);
        for (int c = 0; c < 3; ++c) method->AddInstances(c, taught[c]);
        method->UpdateTopics();
        return method->Distances(target);
    };
    int ignored = 0;
    for (const auto& method : MethodNames()) {
        const auto reference = distances(SmallParams(method));
        for (const auto& [field, value] : other) {
            if (UsesParameter(method, field)) continue;
            auto params = SmallParams(method);
            params.Set(field, value);
            EXPECT_EQ(distances(params), reference) << method << " " << field << "=" << value;
            ++ignored;
        }
    }
    EXPECT_GT(ignored, 30);
}

TEST(MethodTest, RestoredWithoutFeaturesAMethodRefusesChangesWithATypedError) {
    SyntheticCategories data(2, 3, 5);
    const FeatureMatrix pool = data.Pool(4, kRows);
    auto params = SmallParams("hybrid");
    auto method = CreateMethod(params, pool);
    for (int c = 0; c < 2; ++c) method->AddInstances(c, AsViews(data.Views(c, 2, kRows)));
    ByteWriter state;
    method->Save(state);
    ByteWriter caches;
    method->SaveCaches(caches);
    auto light = CreateEmptyMethod(params);
    ByteReader state_in(state.bytes(), "state");
    ByteReader caches_in(caches.bytes(), "caches");
    const std::vector<int> counts = {2, 2};
    ASSERT_TRUE(light->LoadWithoutFeatures(state_in, caches_in, counts));
    EXPECT_FALSE(light->HasFeatures());
    EXPECT_EQ(light->NumInstances(1), 2);
    const ViewFeatures target = AsView(data.View(0, kRows));
    EXPECT_EQ(light->Distances(target), method->Distances(target));
    const auto more = AsViews(data.Views(0, 1, kRows));
    // hybrid's generic half recomputes every stored histogram from its spin images.
    EXPECT_EQ(light->FeaturesNeededToAdd(0), (std::vector<int>{0, 1}));
    EXPECT_THROW(light->AddInstances(0, more), FeaturesNotAttached);
    EXPECT_THROW(light->RemoveCategory(0), FeaturesNotAttached);
    EXPECT_THROW(light->UpdateTopics(), FeaturesNotAttached);
    EXPECT_THROW((void)light->Instance(0, 0), FeaturesNotAttached);
    EXPECT_EQ(light->NumCategories(), 2);  // nothing changed
    std::vector<std::vector<ViewFeatures>> stored(2);
    for (int c = 0; c < 2; ++c) {
        for (int i = 0; i < 2; ++i) stored[c].push_back(method->Instance(c, i));
    }
    light->AttachFeatures(stored);
    EXPECT_THROW(light->AttachFeatures(stored), FeaturesNotAttached);
    method->AddInstances(0, more);
    light->AddInstances(0, more);
    EXPECT_EQ(light->Distances(target), method->Distances(target));
    // Race cannot recognize without the spin images: false, and nothing restored.
    auto race = CreateMethod(SmallParams("race"), FeatureMatrix());
    race->AddInstances(0, more);
    ByteWriter race_state;
    race->Save(race_state);
    ByteWriter race_caches;
    race->SaveCaches(race_caches);
    auto race_light = CreateEmptyMethod(SmallParams("race"));
    ByteReader race_in(race_state.bytes(), "state");
    ByteReader race_caches_in(race_caches.bytes(), "caches");
    EXPECT_FALSE(race_light->LoadWithoutFeatures(race_in, race_caches_in, std::vector<int>{1}));
    EXPECT_TRUE(race_light->HasFeatures());
    EXPECT_EQ(race_light->NumCategories(), 0);
}

// What a method over shared words wrote as its caches before version 2 (OEHC 1: no padding
// before each block of stored representations), made from the current bytes.
std::vector<std::uint8_t> AsWordCachesVersion1(const std::vector<std::uint8_t>& current) {
    ByteReader in(current, "current caches");
    ByteWriter out;
    EXPECT_EQ(in.ExpectHeader("OEHC", 2), 2u);
    out.Header("OEHC", 1);
    const auto categories = in.Get<std::uint64_t>();
    out.Put<std::uint64_t>(categories);
    for (std::uint64_t c = 0; c < categories; ++c) {
        const auto count = in.Get<std::uint64_t>();
        out.Put<std::uint64_t>(count);
        for (std::uint64_t i = 0; i < count; ++i) {
            out.PutArray<std::int32_t>(in.GetArray<std::int32_t>());
        }
        for (int block = 0; block < 2; ++block) {  // whole, then specific
            in.SkipPadding(alignof(float));
            const auto rows = in.Get<std::uint64_t>();
            out.Put<std::uint64_t>(rows);
            for (std::uint64_t i = 0; i < rows; ++i) out.PutArray<float>(in.GetArray<float>());
        }
    }
    out.PutBytes(in.Take(in.size() - in.offset()));  // the derived models, unchanged
    return out.Release();
}

// `bytes` at offset `shift` of a new buffer (shift 1: every float in them misaligned).
std::shared_ptr<std::vector<std::uint8_t>> CopyShifted(const std::vector<std::uint8_t>& bytes,
                                                       std::size_t shift) {
    auto buffer = std::make_shared<std::vector<std::uint8_t>>(shift);
    buffer->insert(buffer->end(), bytes.begin(), bytes.end());
    return buffer;
}

// What a method over shared words wrote as its state before version 2 (OEHM 1: no padding before
// each category model), made from the current bytes.
std::vector<std::uint8_t> AsWordStateVersion1(const std::vector<std::uint8_t>& current,
                                              const std::string& method) {
    ByteReader in(current, "current state");
    ByteWriter out;
    EXPECT_EQ(in.ExpectHeader("OEHM", 2), 2u);
    out.Header("OEHM", 1);
    out.PutString(in.GetString());
    out.Put<std::int32_t>(in.Get<std::int32_t>());
    out.PutMatrix(in.GetMatrix());
    out.Put<std::int64_t>(in.Get<std::int64_t>());
    const auto categories = in.Get<std::uint64_t>();
    out.Put<std::uint64_t>(categories);
    for (std::uint64_t c = 0; c < categories; ++c) {
        out.Put<std::int64_t>(in.Get<std::int64_t>());
        out.PutArray<std::int64_t>(in.GetArray<std::int64_t>());
        in.SkipPadding(alignof(float));
        const std::size_t start = in.offset();
        if (method == "hybrid") (void)dictionary::IncrementalKMeans::Load(in);
        if (method == "local-lda") (void)topics::Lda::Load(in);
        out.PutBytes(std::span(current).subspan(start, in.offset() - start));
    }
    out.PutBytes(in.Take(in.size() - in.offset()));  // the shared LDA, unchanged
    return out.Release();
}

// States of version 1 (category dictionaries copied) and 2 (viewed where they lie), aligned or
// shifted by a byte (copied), restore the same method, which then learns as the original does.
TEST(MethodTest, EveryStateVersionAndAlignmentRestoresTheSameMethod) {
    SyntheticCategories data(2, 3, 5);
    const FeatureMatrix pool = data.Pool(4, kRows);
    const ViewFeatures target = AsView(data.View(0, kRows));
    const auto more = AsViews(data.Views(1, 1, kRows));
    for (const std::string name : {"bow", "local-lda", "hybrid"}) {
        SCOPED_TRACE(name);
        const auto params = SmallParams(name);
        auto method = CreateMethod(params, pool);
        for (int c = 0; c < 2; ++c) method->AddInstances(c, AsViews(data.Views(c, 3, kRows)));
        std::vector<std::vector<ViewFeatures>> stored(2);
        for (int c = 0; c < 2; ++c) {
            for (int i = 0; i < 3; ++i) stored[c].push_back(method->Instance(c, i));
        }
        ByteWriter state;
        method->Save(state);
        ByteWriter caches;
        method->SaveCaches(caches);
        const std::vector<std::uint8_t> version1 = AsWordStateVersion1(state.bytes(), name);
        if (name == "hybrid") {
            EXPECT_LT(version1.size(), state.size());  // padded
        }
        auto changed = CreateMethod(params, pool);
        {
            ByteReader in(state.bytes(), "state");
            changed->Load(in, stored);
        }
        changed->AddInstances(1, more);
        for (const auto* bytes : {&state.bytes(), &version1}) {
            for (const std::size_t shift : {0, 1}) {
                SCOPED_TRACE("version " + std::string(bytes == &version1 ? "1" : "2") +
                             ", shifted by " + std::to_string(shift));
                auto buffer = CopyShifted(*bytes, shift);
                const std::span<const std::uint8_t> content(buffer->data() + shift, bytes->size());
                const std::vector<std::uint8_t> before(content.begin(), content.end());
                auto restored = CreateEmptyMethod(params);
                ByteReader state_in(content, "state", buffer);
                ByteReader caches_in(caches.bytes(), "caches");
                ASSERT_TRUE(
                    restored->LoadWithoutFeatures(state_in, caches_in, std::vector<int>{3, 3}));
                EXPECT_TRUE(state_in.AtEnd());
                EXPECT_EQ(restored->Distances(target), method->Distances(target));
                ByteWriter again;
                restored->Save(again);
                EXPECT_EQ(again.bytes(), state.bytes());
                // A change copies what it changes: the viewed bytes stay as they were.
                restored->AttachFeatures(stored);
                restored->AddInstances(1, more);
                EXPECT_EQ(restored->Distances(target), changed->Distances(target));
                EXPECT_TRUE(std::equal(before.begin(), before.end(), content.begin()));
            }
        }
    }
}

// Caches of version 1 (rows copied) and of version 2 (rows viewed where they lie), in an aligned
// buffer or one shifted by a byte (rows copied), restore the same method: the same distances,
// and the same caches saved again.
TEST(MethodTest, EveryCachesVersionAndAlignmentRestoresTheSameMethod) {
    SyntheticCategories data(2, 3, 5);
    const FeatureMatrix pool = data.Pool(4, kRows);
    const ViewFeatures target = AsView(data.View(0, kRows));
    for (const std::string name : {"bow", "lda", "local-lda", "generic", "hybrid"}) {
        SCOPED_TRACE(name);
        const auto params = SmallParams(name);
        auto method = CreateMethod(params, pool);
        for (int c = 0; c < 2; ++c) method->AddInstances(c, AsViews(data.Views(c, 3, kRows)));
        ByteWriter state;
        method->Save(state);
        ByteWriter caches;
        method->SaveCaches(caches);
        const std::vector<std::uint8_t> version1 = AsWordCachesVersion1(caches.bytes());
        ASSERT_LE(version1.size(), caches.size());
        for (const auto* bytes : {&caches.bytes(), &version1}) {
            for (const std::size_t shift : {0, 1}) {
                SCOPED_TRACE("version " + std::string(bytes == &version1 ? "1" : "2") +
                             ", shifted by " + std::to_string(shift));
                auto buffer = CopyShifted(*bytes, shift);
                const std::span<const std::uint8_t> content(buffer->data() + shift, bytes->size());
                auto restored = CreateEmptyMethod(params);
                ByteReader state_in(state.bytes(), "state");
                ByteReader caches_in(content, "caches", buffer);
                buffer.reset();  // the restored method keeps what it views alive
                ASSERT_TRUE(
                    restored->LoadWithoutFeatures(state_in, caches_in, std::vector<int>{3, 3}));
                EXPECT_TRUE(caches_in.AtEnd());
                EXPECT_EQ(restored->Distances(target), method->Distances(target));
                ByteWriter again;
                restored->SaveCaches(again);
                EXPECT_EQ(again.bytes(), caches.bytes());
            }
        }
    }
}

TEST(StackPoolTest, StacksTheSpinImagesOfTheChosenViewsInOrder) {
    SyntheticCategories data(2, 3, 6);
    const auto views = AsViews({data.View(0, 3), data.View(1, 0), data.View(1, 4)});
    const FeatureMatrix all = StackPool(views);
    ASSERT_EQ(all.rows(), 7);
    EXPECT_TRUE((all.topRows(3).array() == views[0].spin_images.array()).all());
    EXPECT_TRUE((all.bottomRows(4).array() == views[2].spin_images.array()).all());
    const std::vector<std::size_t> some = {2, 0};
    const FeatureMatrix chosen = StackPool(views, some);
    ASSERT_EQ(chosen.rows(), 7);
    EXPECT_TRUE((chosen.topRows(4).array() == views[2].spin_images.array()).all());
    const auto mixed = AsViews({data.View(0, 3), FeatureMatrix::Constant(2, 7, 0.1f)});
    EXPECT_THROW(StackPool(mixed), InvalidInput);
}

// A block of stored representations owns its rows or views another owner's; copies and moves
// (what the vector of a method's categories does) keep both kinds pointing at live rows.
TEST(RowBlockTest, OwnedAndViewedBlocksSurviveCopiesAndMoves) {
    using detail::RowBlock;
    const auto row = [](float a, float b, float c) {
        Vector v(3);
        v << a, b, c;
        return v;
    };
    RowBlock owned;
    owned.Reset(2, 3);
    owned.SetRow(0, row(1, 2, 3));
    owned.SetRow(1, row(4, 5, 6));
    EXPECT_THROW(owned.SetRow(2, row(0, 0, 0)), std::logic_error);
    EXPECT_THROW(owned.SetRow(0, Vector::Zero(2)), std::logic_error);
    auto arena = std::make_shared<std::vector<float>>(std::vector<float>{7, 8, 9, 10, 11, 12});
    RowBlock viewed;
    viewed.View(arena->data(), 2, 3, 3, arena);
    EXPECT_THROW(viewed.SetRow(0, row(0, 0, 0)), std::logic_error);  // not its own rows

    RowBlock owned_copy = owned;
    EXPECT_NE(owned_copy.Row(0).data(), owned.Row(0).data());  // its own floats
    owned.SetRow(0, row(-1, -1, -1));
    EXPECT_EQ(owned_copy.Row(0)[0], 1.0f);
    RowBlock viewed_copy = viewed;
    EXPECT_EQ(viewed_copy.Row(1).data(), arena->data() + 3);  // the same owner's floats

    std::vector<RowBlock> blocks;
    blocks.push_back(std::move(owned_copy));
    blocks.push_back(std::move(viewed_copy));
    arena.reset();                                                // the views keep the arena alive
    for (int grow = 0; grow < 20; ++grow) blocks.emplace_back();  // reallocations move them
    blocks.erase(blocks.begin() + 2);
    const auto rows_of = [](const RowBlock& block) {
        std::vector<float> floats;
        for (std::size_t i = 0; i < block.rows(); ++i) {
            floats.insert(floats.end(), block.Row(i).begin(), block.Row(i).end());
        }
        return floats;
    };
    ASSERT_EQ(blocks[0].rows(), 2u);
    EXPECT_EQ(rows_of(blocks[0]), (std::vector<float>{1, 2, 3, 4, 5, 6}));
    EXPECT_EQ(rows_of(blocks[1]), (std::vector<float>{7, 8, 9, 10, 11, 12}));
    EXPECT_EQ(blocks[2].rows(), 0u);
}

// Restored rows lie in the caches each after its length: viewed in place where they are aligned
// and kept alive, copied otherwise (an older caches version, a reader without an owner); either
// way the same rows.
TEST(RowBlockTest, RowsAreViewedWhereTheyLieOrCopied) {
    using detail::RowBlock;
    // Two rows of three floats, each after a 64-bit length, as PutRows writes them.
    ByteWriter out;
    out.Put<std::uint64_t>(2);
    out.PutArray<float>(std::vector<float>{0.1f, 0.2f, 0.3f});
    out.PutArray<float>(std::vector<float>{0.4f, 0.5f, 0.6f});
    const std::vector<float> expected{0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
    const auto rows_of = [](const RowBlock& block) {
        std::vector<float> floats;
        for (std::size_t i = 0; i < block.rows(); ++i) {
            floats.insert(floats.end(), block.Row(i).begin(), block.Row(i).end());
        }
        return floats;
    };
    constexpr std::size_t kStride = sizeof(std::uint64_t) + 3 * sizeof(float);
    // An 8-byte aligned copy, and one shifted by a byte.
    auto aligned = std::make_shared<std::vector<std::uint64_t>>(out.size() / 8 + 1);
    std::memcpy(aligned->data(), out.bytes().data(), out.size());
    const auto* at = reinterpret_cast<const std::uint8_t*>(aligned->data()) + 16;
    auto shifted = std::make_shared<std::vector<std::uint8_t>>(out.size() + 1);
    std::memcpy(shifted->data() + 1, out.bytes().data(), out.size());

    RowBlock viewed;
    viewed.ViewOrCopy(at, 2, 3, kStride, aligned);
    EXPECT_EQ(viewed.Row(0).data(), reinterpret_cast<const float*>(at));
    EXPECT_EQ(viewed.stride(), kStride / sizeof(float));
    EXPECT_EQ(rows_of(viewed), expected);
    EXPECT_THROW(viewed.SetRow(0, Vector::Zero(3)), std::logic_error);

    RowBlock unowned;
    unowned.ViewOrCopy(at, 2, 3, kStride, nullptr);
    EXPECT_NE(unowned.Row(0).data(), reinterpret_cast<const float*>(at));
    EXPECT_EQ(unowned.stride(), 3u);
    EXPECT_EQ(rows_of(unowned), expected);

    RowBlock misaligned;
    misaligned.ViewOrCopy(shifted->data() + 17, 2, 3, kStride, shifted);
    EXPECT_EQ(misaligned.stride(), 3u);
    EXPECT_EQ(rows_of(misaligned), expected);

    aligned.reset();  // the view keeps its owner alive
    EXPECT_EQ(rows_of(viewed), expected);
    EXPECT_THROW(viewed.View(nullptr, 2, 3, 2, nullptr), std::logic_error);
}

}  // namespace
}  // namespace oe3d::representation
