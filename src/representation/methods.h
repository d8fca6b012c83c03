// Private to oe3d::representation: the constructors of the factory table (method.cpp), one per
// method file, and the checks every method shares.
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "oe3d/representation/method.h"

namespace oe3d::representation::detail {

// One per method file. `pool` is null for an empty method that Load will fill (and for the
// methods that need no pool).
std::unique_ptr<Method> CreateBow(const MethodParams& params, const FeatureMatrix* pool);
std::unique_ptr<Method> CreateLda(const MethodParams& params, const FeatureMatrix* pool);
std::unique_ptr<Method> CreateLocalLda(const MethodParams& params, const FeatureMatrix* pool);
std::unique_ptr<Method> CreateGeneric(const MethodParams& params, const FeatureMatrix* pool);
std::unique_ptr<Method> CreateHybrid(const MethodParams& params, const FeatureMatrix* pool);
std::unique_ptr<Method> CreateRace(const MethodParams& params, const FeatureMatrix* pool);
std::unique_ptr<Method> CreateEsf(const MethodParams& params, const FeatureMatrix* pool);

// hybrid: the number of words of category `category`'s dictionary (for tests and reports);
// -1 for other methods.
int SpecificWords(const Method& method, int category);

// Throws InvalidInput for a view whose spin images are not `bins` wide (when bins > 0; else
// they must all have the first view's width) or not finite. Returns the views' width.
int CheckSpinImages(std::string_view method, std::span<const features::ViewFeatures> views,
                    int bins);

// Throws InvalidInput for a target whose spin images are not `bins` wide (when it has any and
// bins >= 0; -1 = any width) or not finite.
void CheckTarget(std::string_view method, const features::ViewFeatures& target, int bins);

// Throws InvalidArgument unless 0 <= category < num_categories.
void CheckCategory(std::string_view method, int category, int num_categories);

}  // namespace oe3d::representation::detail
