// Seeded, stratified cross-validation folds and the shared dictionary's pool (Kasaei 2019,
// section V-B: 10-fold cross-validation; "a pool of objects using 75% of the training data").
//
// Folds depend only on the labelled set, the seed and the split kind: every method evaluated
// at one seed sees exactly the same folds. The definitions are in docs/evaluation.md.
#pragma once

#include <cstddef>
#include <cstdint>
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

}  // namespace oe3d::evaluation
