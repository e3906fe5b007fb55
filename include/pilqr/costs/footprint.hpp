// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// A vehicle's footprint for distance terms: its rectangle covered by circles
// on its long axis (shapes/oriented_box.hpp: coverByCircles), or one circle.
// The circles move with the agent's pose z = (px, py, theta): centre
// c = p + o (cos theta, sin theta) for an offset o along the heading.
//
// squaredHingeBelow() is the one cost every footprint term sums: (d - D)^2
// while the distance d = |delta| between two circle centres is below D
// (D = the radii plus a clearance), with its derivatives on delta.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "pilqr/core/term_arguments.hpp"

namespace pilqr {

struct Footprint {
  std::vector<double> offsets{0.0};  // m along the heading from the pose
  double radius = 0.0;               // m

  double maxOffset() const;
  // The rectangle by the fewest circles reaching at most max_overhang beyond its sides (or `circles` of them).
  static Footprint rectangle(double length, double width, int circles = 0, double max_overhang = 0.3);
  static Footprint circle(double radius);
  // Circles of radius width / 2 centred on the axis from end to end (`points` of them, at least 2; 0: one per
  // width of length, plus one): the capsule through the rectangle's corners. What a road's edge sees of the
  // rectangle: exact against a straight edge the car is aligned with, where the cover above overhangs its sides.
  static Footprint capsule(double length, double width, int points = 0);
};

// The footprint of a term's arguments: `length` and `width` (a rectangle,
// optional `circles`), or `radius`; `element` picks one of two values
// written as a list (a pair term's [first, second]), -1 for a plain number.
Footprint footprintArgument(const TermArguments& args, int element = -1, const char* length = "length",
                            const char* width = "width", const char* radius = "radius");

struct CircleHinge {
  bool active = false;
  double value = 0.0;
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
  Eigen::Matrix2d hessian = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d hessian_gauss_newton = Eigen::Matrix2d::Zero();
};

CircleHinge squaredHingeBelow(const Eigen::Vector2d& delta, double D);

// A circle centre of a pose and its derivatives in theta.
struct CircleCentre {
  Eigen::Vector2d c, dtheta, d2theta;
};
CircleCentre circleCentre(double px, double py, double theta, double offset);
// The same from cos(theta) and sin(theta), for the circles of one footprint at one pose (one sine and cosine).
CircleCentre circleCentre(double px, double py, double cos_theta, double sin_theta, double offset);

// A function f(c) of a circle centre seen on the pose z = (px, py, theta):
// given f's gradient g and Hessian H in c, its gradient J' g and Hessian
// J' H J + (g . c'') e3 e3' in z (J = dc/dz). With offset 0 theta drops out.
struct PoseDerivatives {
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
};
PoseDerivatives onPose(const CircleCentre& c, const Eigen::Vector2d& g, const Eigen::Matrix2d& H);

// The footprint of a distance constraint or road term: `length` and `width`
// (a rectangle, optional `circles`), `width` alone (one circle of radius
// width / 2) or `radius` (one circle); `fallback` when none is given. An
// agent without a heading (heading false) is the one circle around it all
// (a rectangle's: of radius half its diagonal). `capsule`: a rectangle as
// Footprint::capsule (the road's edges), else as Footprint::rectangle.
Footprint vehicleFootprint(const TermArguments& args, bool heading, std::optional<double> fallback_radius = {},
                           bool capsule = false);
// The one circle around a footprint (what an agent without a heading uses).
Footprint enclosingCircle(const Footprint& footprint);

}  // namespace pilqr
