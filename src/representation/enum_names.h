// The text names of the representation module's enums (MethodParams' fields, distance.h).
#pragma once

#include "core/param_table.h"
#include "oe3d/representation/method.h"

namespace oe3d::representation::detail {

inline constexpr oe3d::detail::EnumName<DistanceKind> kDistanceNames[] = {
    {DistanceKind::kChiSquared, "chi-squared"},
    {DistanceKind::kJensenShannon, "jensen-shannon"},
    {DistanceKind::kEuclidean, "euclidean"},
    {DistanceKind::kManhattan, "manhattan"},
};

}  // namespace oe3d::representation::detail
