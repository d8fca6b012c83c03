// Seeded, stratified cross-validation folds and the shared dictionary's pool (Kasaei 2019,
// section V-B: 10-fold cross-validation; "a pool of objects using 75% of the training data").
//
// Folds depend only on the labelled set, the seed and the split kind: every method evaluated
// at one seed sees exactly the same folds. The definitions are in docs/evaluation.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "oe3d/evaluation/labelled_set.h"

namespace oe3d::evaluation {

enum class SplitKind {
    kView,      // the paper: views are dealt to folds, stratified per category
    kInstance,  // whole physical objects are held out, stratified per category
};

SplitKind ParseSplitKind(std::string_view text);  // "view" | "instance"; InvalidArgument else
std::string_view SplitKindName(SplitKind kind);

// Test views of each fold: result[f] is the sorted list of the views fold f holds out; every
// view is in exactly one fold.
//
// kView: the views of each category (in index order) are shuffled with Rng(seed).Fork(c) and
// dealt round-robin to the folds, the dealing continuing from category to category, so that
// every fold holds floor or ceil of 1/k of each category and of the whole set.
// kInstance: the same, dealing each category's instances instead of its views (a
// leave-one-instance-out split when folds equals the instance count). Throws InvalidInput when
// the set has no instances or a category has fewer than two instances (it would vanish from
// a training fold), InvalidArgument when folds < 2 or a fold would be empty.
std::vector<std::vector<std::size_t>> MakeFolds(const LabelledSet& set, int folds, SplitKind kind,
                                                std::uint64_t seed);

// The views not in `test` (both sorted), in increasing order.
std::vector<std::size_t> Complement(std::size_t n, std::span<const std::size_t> test);

// A seeded sample of round(fraction * |views|) of `views` (at least one), returned sorted:
// the shared dictionary's pool. fraction in (0, 1]; InvalidArgument else.
std::vector<std::size_t> SamplePool(std::span<const std::size_t> views, double fraction,
                                    std::uint64_t seed);

// The pool's size limit by default: a million spin images (612 MB at the paper's 153 bins), far
// above restaurant20's pools (under 80,000), so that it binds only on sets of about ten thousand
// views and more, where an uncapped pool would take gigabytes and its k-means hours.
inline constexpr std::int64_t kDefaultPoolMaxRows = 1000000;

// SamplePool's sample capped at `max_rows` spin images (rows(v): view v's): the sample's views
// are taken in their seeded order while the rows taken fit, and returned sorted, so that a
// sample within the cap is SamplePool's exactly; at least one view. max_rows >= 1, else
// InvalidArgument.
std::vector<std::size_t> SamplePool(std::span<const std::size_t> views, double fraction,
                                    std::uint64_t seed, std::int64_t max_rows,
                                    const std::function<std::size_t(std::size_t)>& rows);

}  // namespace oe3d::evaluation
