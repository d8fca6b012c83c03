// Distances between histograms (and squared Euclidean between spin images), used by every
// method's Distances and by the agent's colour channel. They live here, not in oe3d::learning,
// because representation::Method::Distances needs them.
//
// All take two equal-length contiguous float spans and accumulate in double, so the result
// does not depend on how a caller slices its data. Unequal lengths are an internal error
// (assert); callers check shapes once.
#pragma once

#include <span>

#include "oe3d/representation/method.h"

namespace oe3d::representation {

// Chi-squared as the paper uses it (Kasaei, IROS 2019, eq. 4): 0.5 * sum (p-q)^2 / (p+q),
// bins with p+q = 0 skipped. For normalised histograms the value lies in [0, 1].
double ChiSquared(std::span<const float> p, std::span<const float> q);

// out[r] = ChiSquared(p, rows[r]) for every row, bit for bit, faster than one at a time.
void ChiSquaredToRows(std::span<const float> p, std::span<const std::span<const float>> rows,
                      std::span<double> out);

// Jensen-Shannon divergence with natural logarithms:
// 0.5 * sum p log(2p/(p+q)) + 0.5 * sum q log(2q/(p+q)), 0 log 0 = 0. In [0, ln 2].
double JensenShannon(std::span<const float> p, std::span<const float> q);

// sqrt(sum (p-q)^2).
double Euclidean(std::span<const float> p, std::span<const float> q);

// sum (p-q)^2 (RACE's spin-image distance).
double SquaredEuclidean(std::span<const float> p, std::span<const float> q);

// sum |p-q|.
double Manhattan(std::span<const float> p, std::span<const float> q);

// True when every bin is in [0, 1] up to float rounding (NaN is not): what the bins of a
// normalised histogram, of topic proportions or of phi are. Decoders check saved values with
// it, so that a corrupted one cannot make a distance overflow into NaN.
bool BinsInUnitRange(std::span<const float> bins);

// The distance `kind`.
double HistogramDistance(DistanceKind kind, std::span<const float> p, std::span<const float> q);

// out[r] = HistogramDistance(kind, p, rows[r]) for every row, bit for bit (ChiSquaredToRows for
// chi-squared).
void HistogramDistances(DistanceKind kind, std::span<const float> p,
                        std::span<const std::span<const float>> rows, std::span<double> out);

// Text names as MethodParams uses them: "chi-squared", "jensen-shannon", "euclidean",
// "manhattan". ParseDistanceKind throws InvalidArgument for another name.
const char* DistanceKindName(DistanceKind kind);
DistanceKind ParseDistanceKind(std::string_view name);

}  // namespace oe3d::representation
