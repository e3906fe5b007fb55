// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// A 2-D polyline parametrized by arc length, smoothed at its vertices, with
// the projection of a point onto it and that projection's exact first and
// second derivatives: what a lane term needs (lateral offset, heading, progress).
//
// Smoothing (why: the raw polyline's heading jumps at every vertex, and so
// would a cost's gradient). Each interior vertex is replaced by the circular
// arc tangent to both of its segments; the arc's tangent length (vertex to
// where the arc starts, on either segment) is
//     T = min(blend_radius * tan(|phi| / 2), half of either adjacent segment),
// phi the turning angle, so the arc's radius is blend_radius unless the
// segments are too short for it (then smaller: T / tan(|phi| / 2)). Between
// arcs the curve runs on the original segments. The curve is C1 (its
// tangent is continuous), reproduces a sampled circle (equal segments, equal
// turns: arcs of the circle's radius), and arc length along it is exact.
// What that makes continuous, at a query point p off the curve:
//   - lateral offset d(p): C1 everywhere (its gradient is the curve's normal);
//     its Hessian jumps where an arc meets a segment;
//   - heading theta(p), arc length s(p): continuous; their gradients are
//     continuous across each vertex's arc but jump where it meets a segment
//     (by kappa t / (1 - kappa d): zero on the curve's own straight parts);
//   - all of it only while p is closer to the curve than the smallest arc
//     radius on an arc's inner side (minRadius()): beyond that, the closest
//     point is no longer unique.
// Before simplifying, nearly collinear points closer than simplify_tolerance
// to the line through their neighbours are dropped (Douglas-Peucker), so that
// the dense, noisy vertices of real maps (US-101's lanelets: segments of 2 mm)
// do not force arcs of centimetres.
//
// The first and last segments extend as straight lines beyond the ends, so
// that s < 0 and s > length() and the lateral offset there stay smooth.
//
// Projection from a hint (the previous knot's s): a local descent along the
// curve, from the piece (segment or arc) holding the hint, forward or backward
// while the closest point of the current piece is its end, to the nearest
// local minimum of the distance; then the closest point within arc length
// 2 |p - point| of it is taken (the inside of a bend sharper than the offset).
// It never moves further along the curve than that, so it does not jump to
// another part of a lane that curves back (a U-turn, a lane passing near
// itself), where a search over all segments does.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace pilqr {

struct PolylineOptions {
  double blend_radius = 10.0;         // m: radius of the vertex arcs where the segments allow it
  double simplify_tolerance = 0.01;   // m: points this close to their neighbours' line are dropped; 0: none
};

// The closest point of the smoothed curve to a query point p, and derivatives
// with respect to p = (px, py). Angles in rad, lengths in m.
struct PolylineProjection {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();    // closest point of the curve
  Eigen::Vector2d tangent = Eigen::Vector2d::UnitX();  // unit tangent there
  Eigen::Vector2d normal = Eigen::Vector2d::UnitY();   // unit left normal
  double s = 0.0;          // arc length of `point` (< 0 / > length(): on the extension)
  double lateral = 0.0;    // signed offset of p: (p - point) . normal, left positive
  double heading = 0.0;    // tangent heading, unwrapped along the curve (continuous in s)
  double curvature = 0.0;  // signed (left turn positive), 1/m; piecewise constant
  int piece = 0;           // index of the segment or arc holding `point`
  // Gradients (d/dp) and Hessians (d2/dp2).
  Eigen::Vector2d ds = Eigen::Vector2d::Zero(), dlateral = Eigen::Vector2d::Zero(),
                  dheading = Eigen::Vector2d::Zero();
  Eigen::Matrix2d d2s = Eigen::Matrix2d::Zero(), d2lateral = Eigen::Matrix2d::Zero(),
                  d2heading = Eigen::Matrix2d::Zero();
};

class Polyline {
 public:
  // Throws std::invalid_argument naming the point (0-based index) for fewer
  // than 2 points, a non-finite coordinate, consecutive points closer than
  // 1e-6 m, or a turn of more than 179 degrees at a point (a spike).
  explicit Polyline(std::vector<Eigen::Vector2d> points, PolylineOptions options = {});

  double length() const { return length_; }
  // The points kept after simplification (the first and last always are).
  const std::vector<Eigen::Vector2d>& vertices() const { return vertices_; }
  int pieceCount() const { return static_cast<int>(pieces_.size()); }
  // Smallest arc radius (infinity for a straight polyline).
  double minRadius() const { return min_radius_; }

  // The smoothed curve at arc length s (extended straight beyond the ends).
  Eigen::Vector2d pointAt(double s) const;
  double headingAt(double s) const;
  double curvatureAt(double s) const;

  // The closest point over the whole curve (the first of equals).
  PolylineProjection project(const Eigen::Vector2d& p) const;
  // The closest point reached by a local descent from arc length s_hint.
  PolylineProjection project(const Eigen::Vector2d& p, double s_hint) const;

 private:
  struct Piece {
    double s0 = 0.0, length = 0.0;
    Eigen::Vector2d start = Eigen::Vector2d::Zero();
    double heading0 = 0.0;  // unwrapped heading at the start
    double kappa = 0.0;     // 0: a segment; else an arc of radius 1 / |kappa|
    Eigen::Vector2d center = Eigen::Vector2d::Zero();  // arcs only
    double radius = 0.0, angle0 = 0.0;                 // arcs: start angle of (start - center)
    // Its point at half its length: every point of the piece is within length / 2 of it (the whole-curve
    // search skips a piece that cannot be closer than the best so far).
    Eigen::Vector2d middle = Eigen::Vector2d::Zero();
    // Kept from the construction, because every projection asks for them
    // (a sine and a cosine each): a segment's unit tangent, an arc's two ends.
    Eigen::Vector2d direction = Eigen::Vector2d::Zero();
    Eigen::Vector2d first = Eigen::Vector2d::Zero(), last = Eigen::Vector2d::Zero();
  };
  // Consecutive pieces with a circle around all of them: a search skips the whole run when even the circle is
  // further than the best so far (a road edge of a few hundred pieces is then a few dozen checks).
  struct Chunk {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double radius = 0.0;  // every point of its pieces is within this of the centre
    int first = 0, end = 0;
    bool skippable = true;  // false when it holds an end piece (they extend without end)
  };
  static constexpr int kChunkPieces = 8;
  enum class Clamp { kInside, kBelow, kAbove };
  struct Foot {
    double u = 0.0;  // local arc length on the piece
    Clamp clamp = Clamp::kInside;
  };

  Foot footOn(int piece, const Eigen::Vector2d& p) const;
  // Whether every point of the chunk is further from p than `distance`.
  bool chunkBeyond(const Chunk& chunk, const Eigen::Vector2d& p, double distance) const {
    const double reach = chunk.radius + distance;
    return chunk.skippable && (p - chunk.centre).squaredNorm() > reach * reach * (1.0 + 1e-12);
  }
  PolylineProjection finish(int piece, double u, const Eigen::Vector2d& p) const;
  int pieceAt(double s) const;
  void pointAndTangent(int piece, double u, Eigen::Vector2d& point, Eigen::Vector2d& tangent) const;
  // The point alone (the searches compare distances only).
  Eigen::Vector2d pointOn(int piece, double u) const;

  std::vector<Eigen::Vector2d> vertices_;
  std::vector<Piece> pieces_;
  std::vector<Chunk> chunks_;
  double length_ = 0.0;
  double min_radius_ = 0.0;
};

}  // namespace pilqr
