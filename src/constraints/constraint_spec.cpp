#include "pilqr/constraints/constraint_spec.hpp"

namespace pilqr {

std::string_view constraintTypeName(ConstraintType type) {
  switch (type) {
    case ConstraintType::kMinDistance: return "min_distance";
    case ConstraintType::kObstacle: return "obstacle";
    case ConstraintType::kHalfplane: return "halfplane";
  }
  return "unknown";
}

}  // namespace pilqr
