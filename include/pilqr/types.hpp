#pragma once
// Eigen aliases used across pilqr: dynamic sizes, double precision, and the
// Ref types through which callers pass preallocated storage.
#include <Eigen/Core>

namespace pilqr {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using VectorRef = Eigen::Ref<Vector>;
using ConstVectorRef = Eigen::Ref<const Vector>;
using MatrixRef = Eigen::Ref<Matrix>;
using ConstMatrixRef = Eigen::Ref<const Matrix>;

}  // namespace pilqr
