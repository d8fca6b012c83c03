// Private to oe3d::representation: the constructors CreateMethod dispatches to, and helpers
// the methods share.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "oe3d/representation/method.h"

namespace oe3d::representation::detail {

// `race` (race.cpp).
std::unique_ptr<Method> CreateRace(const MethodParams& params);

// bow, lda, local-lda, generic, hybrid (histogram_methods.cpp). `pool` is null for an empty
// method that Load will fill.
std::unique_ptr<Method> CreateHistogramMethod(const MethodParams& params,
                                              const FeatureMatrix* pool);

// hybrid: the number of words of category `category`'s dictionary (for tests and reports);
// -1 for other methods.
int SpecificWords(const Method& method, int category);

// Throws InvalidArgument unless 0 <= category <= num_categories (== adds one) and there is at
// least one view; InvalidInput for a view whose width is not `bins` (when bins > 0) or that is
// not finite. Returns the views' width.
int CheckViews(std::string_view method, int category, int num_categories,
               std::span<const FeatureMatrix> views, int bins);

// Throws InvalidArgument unless 0 <= category < num_categories.
void CheckCategory(std::string_view method, int category, int num_categories);

}  // namespace oe3d::representation::detail
