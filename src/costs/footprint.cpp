// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/costs/footprint.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pilqr/shapes/oriented_box.hpp"

namespace pilqr {

double Footprint::maxOffset() const {
  double m = 0.0;
  for (double o : offsets) m = std::max(m, std::abs(o));
  return m;
}

Footprint Footprint::rectangle(double length, double width, int circles, double max_overhang) {
  const int n = circles > 0 ? circles : circlesForOverhang(length, width, max_overhang);
  const CircleCover cover = coverByCircles(length, width, n);
  return {cover.offsets, cover.radius};
}

Footprint Footprint::circle(double radius) { return {{0.0}, radius}; }

Footprint Footprint::capsule(double length, double width, int points) {
  const int n = points >= 2 ? points : std::max(2, static_cast<int>(std::ceil(length / width)) + 1);
  Footprint f{{}, 0.5 * width};
  for (int i = 0; i < n; ++i) f.offsets.push_back(-0.5 * length + length * i / (n - 1));
  return f;
}

namespace {
double numberOrElement(const TermArguments& args, const char* key, int element) {
  const TermValue& v = args.value(key);
  if (v.kind == TermValue::Kind::kList) {
    if (element < 0 || v.list.size() != 2) args.fail(key, "must be a number (or [first, second] for a pair term)");
    if (v.list[element].kind != TermValue::Kind::kNumber) args.fail(key, "must be a number", element);
    if (!(v.list[element].number > 0.0)) args.fail(key, "must be positive", element);
    return v.list[element].number;
  }
  const double x = args.number(key);
  if (!(x > 0.0)) args.fail(key, "must be positive");
  return x;
}
}  // namespace

Footprint footprintArgument(const TermArguments& args, int element, const char* length, const char* width,
                            const char* radius) {
  if (args.has(length) || args.has(width)) {
    const double L = numberOrElement(args, length, element), W = numberOrElement(args, width, element);
    int circles = 0;
    if (args.has("circles")) {
      circles = args.integer("circles");
      if (circles < 1 || circles > 8) args.fail("circles", "must be 1 to 8");
    }
    return Footprint::rectangle(L, W, circles);
  }
  if (args.has(radius)) return Footprint::circle(numberOrElement(args, radius, element));
  args.fail(length, std::string("needs ") + length + " and " + width + " (a rectangle) or " + radius);
}

CircleHinge squaredHingeBelow(const Eigen::Vector2d& delta, double D) {
  CircleHinge h;
  const double sq = delta.squaredNorm();
  if (sq >= D * D) return h;
  h.active = true;
  // Centres that coincide: the push direction is undefined; a tiny distance keeps the value's derivatives finite.
  const double d = std::max(std::sqrt(sq), 1e-9);
  const double gap = d - D;
  h.value = gap * gap;
  const Eigen::Vector2d n = delta / d;
  h.gradient = 2.0 * gap * n;
  h.hessian_gauss_newton = 2.0 * n * n.transpose();
  h.hessian = h.hessian_gauss_newton + (2.0 * gap / d) * (Eigen::Matrix2d::Identity() - n * n.transpose());
  return h;
}

CircleCentre circleCentre(double px, double py, double theta, double offset) {
  return circleCentre(px, py, std::cos(theta), std::sin(theta), offset);
}

CircleCentre circleCentre(double px, double py, double c, double s, double offset) {
  return {Eigen::Vector2d(px + offset * c, py + offset * s), Eigen::Vector2d(-offset * s, offset * c),
          Eigen::Vector2d(-offset * c, -offset * s)};
}

}  // namespace pilqr

namespace pilqr {

PoseDerivatives onPose(const CircleCentre& c, const Eigen::Vector2d& g, const Eigen::Matrix2d& H) {
  Eigen::Matrix<double, 2, 3> J;
  J << 1.0, 0.0, c.dtheta(0), 0.0, 1.0, c.dtheta(1);
  PoseDerivatives out;
  out.gradient = J.transpose() * g;
  out.hessian = J.transpose() * H * J;
  out.hessian(2, 2) += g.dot(c.d2theta);
  return out;
}

Footprint enclosingCircle(const Footprint& footprint) {
  return Footprint::circle(footprint.maxOffset() + footprint.radius);
}

Footprint vehicleFootprint(const TermArguments& args, bool heading, std::optional<double> fallback_radius,
                           bool capsule) {
  Footprint f;
  if (args.has("length")) {
    if (!heading) return Footprint::circle(0.5 * std::hypot(args.positive("length"), args.positive("width")));
    if (!capsule) f = footprintArgument(args);
    if (capsule) {
      int points = 0;
      if (args.has("circles")) {
        points = args.integer("circles");
        if (points < 2 || points > 8) args.fail("circles", "must be 2 to 8 (circles from end to end)");
      }
      return Footprint::capsule(args.positive("length"), args.positive("width"), points);
    }
  } else if (args.has("width")) {
    if (args.has("circles")) args.fail("circles", "needs a length (a rectangle) beside the width");
    f = Footprint::circle(0.5 * args.positive("width"));
  } else if (args.has("radius")) {
    f = Footprint::circle(args.positive("radius"));
  } else if (fallback_radius) {
    f = Footprint::circle(*fallback_radius);
  } else {
    args.fail("width", "needs width (a disc of that diameter), length and width (a rectangle) or radius");
  }
  return heading ? f : enclosingCircle(f);
}

}  // namespace pilqr
