// Types shared by every module.
#pragma once

#include <Eigen/Core>

namespace oe3d {

// A set of feature vectors, one per row, row-major float: the layout of spin images,
// dictionaries (one word per row) and topic vectors (one topic per row).
// Dim: (vectors, dimensions)
using FeatureMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A read-only view of a FeatureMatrix, or of floats laid out as one (a dictionary where it lies
// in a loaded memory): binds to either without a copy.
using FeatureMatrixRef = Eigen::Ref<const FeatureMatrix>;

// One feature vector, e.g. a histogram representation of an object.
using Vector = Eigen::VectorXf;

}  // namespace oe3d
