#include "oe3d/evaluation/splits.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "oe3d/core/error.h"

namespace oe3d::evaluation {
namespace {

// restaurant20's layout in small: `categories` x `instances` objects x `views` views, object of
// view i = i % instances (interleaved along the file index, as data/README.md describes), plus
// one irregular category when `ragged`.
// prefix + number (written so, GCC 12's -Wrestrict misfires on "literal" + std::string at -O3).
std::string Name(const char* prefix, int number) {
    std::string name(prefix);
    name += std::to_string(number);
    return name;
}

LabelledSet MakeSet(int categories, int instances, int views, bool ragged = false) {
    LabelledSet set;
    for (int c = 0; c < categories; ++c) {
        set.category_names.push_back(Name("c", c));
        for (int o = 0; o < instances; ++o) {
            set.instance_names.push_back(Name("c", c) + Name("_", o));
        }
        for (int i = 0; i < instances * views; ++i) {
            set.category.push_back(c);
            set.instance.push_back(c * instances + i % instances);
        }
    }
    if (ragged) {  // 3 instances with 1, 4 and 9 views
        const int c = categories;
        set.category_names.push_back("ragged");
        const std::vector<int> counts = {1, 4, 9};
        for (int o = 0; o < 3; ++o) {
            const int id = static_cast<int>(set.instance_names.size());
            set.instance_names.push_back(Name("ragged_", o));
            for (int v = 0; v < counts[static_cast<std::size_t>(o)]; ++v) {
                set.category.push_back(c);
                set.instance.push_back(id);
            }
        }
    }
    return set;
}

void ExpectPartition(const LabelledSet& set, const std::vector<std::vector<std::size_t>>& folds) {
    std::vector<int> seen(set.size(), 0);
    for (const auto& fold : folds) {
        EXPECT_TRUE(std::is_sorted(fold.begin(), fold.end()));
        for (const auto v : fold) ++seen[v];
    }
    for (std::size_t v = 0; v < set.size(); ++v) EXPECT_EQ(seen[v], 1) << "view " << v;
}

TEST(Splits, ViewFoldsAreAStratifiedPartition) {
    const auto set = MakeSet(4, 5, 7, true);  // 35 views per category, 14 ragged
    const auto folds = MakeFolds(set, 10, SplitKind::kView, 1);
    ASSERT_EQ(folds.size(), 10u);
    ExpectPartition(set, folds);
    for (int c = 0; c < set.NumCategories(); ++c) {
        int total = 0;
        for (const auto v : set.category) total += v == c ? 1 : 0;
        for (const auto& fold : folds) {
            int in_fold = 0;
            for (const auto v : fold) in_fold += set.category[v] == c ? 1 : 0;
            EXPECT_GE(in_fold, total / 10) << "category " << c;
            EXPECT_LE(in_fold, (total + 9) / 10) << "category " << c;
        }
    }
    // The dealer runs on across categories: fold sizes differ by at most one.
    std::size_t smallest = set.size(), largest = 0;
    for (const auto& fold : folds) {
        smallest = std::min(smallest, fold.size());
        largest = std::max(largest, fold.size());
    }
    EXPECT_LE(largest - smallest, 1u);
}

TEST(Splits, FoldsDependOnlyOnSetSeedAndKind) {
    const auto set = MakeSet(3, 5, 4);
    EXPECT_EQ(MakeFolds(set, 10, SplitKind::kView, 5), MakeFolds(set, 10, SplitKind::kView, 5));
    EXPECT_NE(MakeFolds(set, 10, SplitKind::kView, 5), MakeFolds(set, 10, SplitKind::kView, 6));
    EXPECT_EQ(MakeFolds(set, 5, SplitKind::kInstance, 5),
              MakeFolds(set, 5, SplitKind::kInstance, 5));
}

TEST(Splits, InstanceFoldsHoldOutWholeObjectsOfEveryCategory) {
    const auto set = MakeSet(4, 5, 12, true);
    for (const int k : {2, 3, 5}) {
        const auto folds = MakeFolds(set, k, SplitKind::kInstance, 3);
        ASSERT_EQ(folds.size(), static_cast<std::size_t>(k));
        ExpectPartition(set, folds);
        for (const auto& fold : folds) {
            const auto train = Complement(set.size(), fold);
            std::set<int> train_instances, train_categories, test_instances;
            for (const auto v : train) {
                train_instances.insert(set.instance[v]);
                train_categories.insert(set.category[v]);
            }
            for (const auto v : fold) test_instances.insert(set.instance[v]);
            for (const int i : test_instances) {
                EXPECT_EQ(train_instances.count(i), 0u) << "instance on both sides, k = " << k;
            }
            EXPECT_EQ(static_cast<int>(train_categories.size()), set.NumCategories());
            // Stratified: each regular category holds out floor or ceil of 5 / k instances.
            std::map<int, std::set<int>> held;
            for (const auto v : fold) held[set.category[v]].insert(set.instance[v]);
            for (int c = 0; c < 4; ++c) {
                EXPECT_GE(static_cast<int>(held[c].size()), 5 / k);
                EXPECT_LE(static_cast<int>(held[c].size()), (5 + k - 1) / k);
            }
        }
    }
}

TEST(Splits, InstanceFoldsEqualToTheInstanceCountAreLeaveOneInstanceOut) {
    const auto set = MakeSet(3, 5, 6);
    const auto folds = MakeFolds(set, 5, SplitKind::kInstance, 9);
    for (const auto& fold : folds) {
        std::map<int, std::set<int>> held;
        for (const auto v : fold) held[set.category[v]].insert(set.instance[v]);
        ASSERT_EQ(held.size(), 3u);
        for (const auto& [category, instances] : held) EXPECT_EQ(instances.size(), 1u);
        EXPECT_EQ(fold.size(), 3u * 6u);
    }
}

TEST(Splits, InstanceSplitNeedsInstances) {
    auto set = MakeSet(2, 3, 4);
    set.instance_names.clear();
    std::fill(set.instance.begin(), set.instance.end(), kNoInstance);
    EXPECT_THROW(MakeFolds(set, 3, SplitKind::kInstance, 1), InvalidInput);
    auto single = MakeSet(2, 1, 4);
    EXPECT_THROW(MakeFolds(single, 2, SplitKind::kInstance, 1), InvalidInput);
    EXPECT_THROW(MakeFolds(MakeSet(2, 3, 4), 1, SplitKind::kView, 1), InvalidArgument);
    EXPECT_THROW(MakeFolds(MakeSet(1, 2, 1), 3, SplitKind::kView, 1), InvalidArgument);
    EXPECT_THROW(ParseSplitKind("object"), InvalidArgument);
}

TEST(Splits, PoolIsASeededSortedSubsetOfTheTrainingViews) {
    std::vector<std::size_t> train;
    for (std::size_t v = 0; v < 200; v += 2) train.push_back(v);
    const auto pool = SamplePool(train, 0.75, 4);
    EXPECT_EQ(pool.size(), 75u);
    EXPECT_TRUE(std::is_sorted(pool.begin(), pool.end()));
    EXPECT_EQ(std::adjacent_find(pool.begin(), pool.end()), pool.end());
    for (const auto v : pool) EXPECT_EQ(v % 2, 0u);
    EXPECT_EQ(pool, SamplePool(train, 0.75, 4));
    EXPECT_NE(pool, SamplePool(train, 0.75, 5));
    EXPECT_EQ(SamplePool(train, 1.0, 4), train);
    EXPECT_THROW(SamplePool(train, 0.0, 4), InvalidArgument);
}

TEST(Splits, ACappedPoolIsTheSamePoolWithinTheCapAndASeededPrefixBeyond) {
    std::vector<std::size_t> train;
    for (std::size_t v = 0; v < 200; v += 2) train.push_back(v);
    const auto rows = [](std::size_t v) { return 10 + v % 7; };  // 10..16 spin images a view
    const auto uncapped = SamplePool(train, 0.75, 4);
    std::int64_t total = 0;
    for (const auto v : uncapped) total += static_cast<std::int64_t>(rows(v));
    // Within the cap (exactly at it, too): the uncapped sample.
    EXPECT_EQ(SamplePool(train, 0.75, 4, kDefaultPoolMaxRows, rows), uncapped);
    EXPECT_EQ(SamplePool(train, 0.75, 4, total, rows), uncapped);
    // Beyond it: fewer views, all from the sample, their rows within the cap, sorted, seeded.
    const auto capped = SamplePool(train, 0.75, 4, 300, rows);
    EXPECT_LT(capped.size(), uncapped.size());
    EXPECT_GE(capped.size(), 300u / 16);
    std::int64_t capped_rows = 0;
    for (const auto v : capped) {
        EXPECT_TRUE(std::binary_search(uncapped.begin(), uncapped.end(), v)) << v;
        capped_rows += static_cast<std::int64_t>(rows(v));
    }
    EXPECT_LE(capped_rows, 300);
    EXPECT_GT(capped_rows, 300 - 16);  // the next view of the order would not have fit
    EXPECT_TRUE(std::is_sorted(capped.begin(), capped.end()));
    EXPECT_EQ(capped, SamplePool(train, 0.75, 4, 300, rows));
    EXPECT_NE(capped, SamplePool(train, 0.75, 5, 300, rows));
    // A cap smaller than any view still keeps one; a cap below 1 is an error.
    EXPECT_EQ(SamplePool(train, 0.75, 4, 1, rows).size(), 1u);
    EXPECT_THROW(SamplePool(train, 0.75, 4, 0, rows), InvalidArgument);
    EXPECT_THROW(SamplePool(train, 1.5, 4, 300, rows), InvalidArgument);
}

TEST(Splits, ComplementOfAFold) {
    const std::vector<std::size_t> test = {1, 3, 4};
    EXPECT_EQ(Complement(6, test), std::vector<std::size_t>({0, 2, 5}));
}

}  // namespace
}  // namespace oe3d::evaluation
