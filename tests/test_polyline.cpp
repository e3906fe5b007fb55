// SPDX-License-Identifier: BSD-3-Clause
// Polyline: construction errors, the vertex arcs, projection against brute
// force, its derivatives against finite differences, continuity across the
// vertices, and the hint's local search on lanes that curve back.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "pilqr/shapes/polyline.hpp"

namespace pilqr {
namespace {

using Eigen::Vector2d;

std::string polylineError(std::vector<Vector2d> points, PolylineOptions options = {}) {
  try {
    Polyline line(std::move(points), options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

double segmentDistance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - a - t * ab).norm();
}

double distanceToVertices(const std::vector<Vector2d>& v, const Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < v.size(); ++i) best = std::min(best, segmentDistance(p, v[i], v[i + 1]));
  return best;
}

// A zigzag of random turns (up to 50 degrees) and segment lengths (4-12 m).
std::vector<Vector2d> randomLane(std::mt19937& rng, int points) {
  std::uniform_real_distribution<double> turn(-50 * M_PI / 180, 50 * M_PI / 180), length(4.0, 12.0);
  std::vector<Vector2d> v{Vector2d(0, 0)};
  double heading = 0.3;
  for (int i = 1; i < points; ++i) {
    v.push_back(v.back() + length(rng) * Vector2d(std::cos(heading), std::sin(heading)));
    heading += turn(rng);
  }
  return v;
}

TEST(Polyline, RejectsTooFewRepeatedNonFiniteAndSpikes) {
  EXPECT_NE(polylineError({Vector2d(0, 0)}).find("at least 2 points, got 1"), std::string::npos);
  EXPECT_NE(polylineError({Vector2d(0, 0), Vector2d(1, 0), Vector2d(1, 0), Vector2d(2, 0)})
                .find("point 2 repeats point 1"),
            std::string::npos);
  EXPECT_NE(polylineError({Vector2d(0, 0), Vector2d(NAN, 0)}).find("point 1 is not finite"), std::string::npos);
  EXPECT_NE(polylineError({Vector2d(0, 0), Vector2d(5, 0), Vector2d(0, 0.01)}).find("turns back"),
            std::string::npos);
  PolylineOptions bad;
  bad.blend_radius = -1;
  EXPECT_NE(polylineError({Vector2d(0, 0), Vector2d(1, 0)}, bad).find("blend_radius"), std::string::npos);
  EXPECT_EQ(polylineError({Vector2d(0, 0), Vector2d(1, 0), Vector2d(1, 1)}), "");
}

TEST(Polyline, StraightLineAndItsExtensions) {
  const Polyline line({Vector2d(0, 0), Vector2d(10, 0), Vector2d(20, 0)});
  EXPECT_EQ(line.vertices().size(), 2u);  // the collinear middle point is dropped
  EXPECT_DOUBLE_EQ(line.length(), 20.0);
  const PolylineProjection a = line.project(Vector2d(5, 2));
  EXPECT_DOUBLE_EQ(a.s, 5.0);
  EXPECT_DOUBLE_EQ(a.lateral, 2.0);
  EXPECT_DOUBLE_EQ(a.heading, 0.0);
  const PolylineProjection before = line.project(Vector2d(-3, -1));
  EXPECT_DOUBLE_EQ(before.s, -3.0);
  EXPECT_DOUBLE_EQ(before.lateral, -1.0);
  EXPECT_DOUBLE_EQ(line.project(Vector2d(25, 1), 19.0).s, 25.0);
}

TEST(Polyline, CornerBecomesAnArcOfTheBlendRadiusTangentToBothSegments) {
  PolylineOptions options;
  options.blend_radius = 5.0;
  const Polyline line({Vector2d(0, 0), Vector2d(20, 0), Vector2d(20, 20)}, options);
  // 90 degrees: tangent length 5 tan(45 deg) = 5 on each leg.
  EXPECT_NEAR(line.length(), 15 + 5 * M_PI / 2 + 15, 1e-12);
  EXPECT_DOUBLE_EQ(line.minRadius(), 5.0);
  EXPECT_NEAR((line.pointAt(15) - Vector2d(15, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((line.pointAt(15 + 5 * M_PI / 2) - Vector2d(20, 5)).norm(), 0, 1e-12);
  // The arc's middle: 5 (sqrt 2 - 1) from the corner, on the bisector.
  const Vector2d middle = line.pointAt(15 + 5 * M_PI / 4);
  EXPECT_NEAR((middle - Vector2d(20, 0)).norm(), 5 * (std::sqrt(2.0) - 1), 1e-12);
  EXPECT_NEAR(line.headingAt(15 + 5 * M_PI / 4), M_PI / 4, 1e-12);
  EXPECT_NEAR(line.curvatureAt(16), 0.2, 1e-12);
  EXPECT_EQ(line.curvatureAt(10), 0.0);
  // Short legs limit the radius: half of a 4 m leg.
  const Polyline tight({Vector2d(0, 0), Vector2d(4, 0), Vector2d(4, 4)}, options);
  EXPECT_NEAR(tight.minRadius(), 2.0, 1e-12);
}

TEST(Polyline, SampledCircleBecomesItsInscribedCircle) {
  // Vertices every 10 degrees on a circle of radius 8 (< the blend radius):
  // every turn's arc is tangent to its two chords at their midpoints, so all
  // arcs are the circle of radius 8 cos(5 deg) about the same centre.
  std::vector<Vector2d> v;
  for (int i = 0; i <= 18; ++i) v.push_back(8.0 * Vector2d(std::cos(i * M_PI / 18), std::sin(i * M_PI / 18)));
  const Polyline line(v);
  const double inner = 8.0 * std::cos(5 * M_PI / 180);
  EXPECT_NEAR(line.minRadius(), inner, 1e-9);
  const double chord_half = 8.0 * std::sin(5 * M_PI / 180);
  for (double s = chord_half + 1e-3; s < line.length() - chord_half - 1e-3; s += 0.05) {
    ASSERT_NEAR(line.pointAt(s).norm(), inner, 1e-9) << s;
    ASSERT_NEAR(line.curvatureAt(s), 1.0 / inner, 1e-9) << s;
  }
}

TEST(Polyline, CurveStaysNearTheVerticesAndIsTangentContinuous) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<Vector2d> v = randomLane(rng, 8);
    const Polyline line(v);
    // Deviation at a vertex: T tan(|phi| / 4) <= 10 tan(25 deg) tan(12.5 deg) < 1.04 m.
    const double h = 1e-4;
    for (double s = 0; s <= line.length(); s += 0.07) {
      ASSERT_LT(distanceToVertices(v, line.pointAt(s)), 1.04);
      const Vector2d step = (line.pointAt(s + h) - line.pointAt(s - h)) / (2 * h);
      // Central differences: O(kappa h) where an arc meets a segment, O(h^2) elsewhere.
      ASSERT_NEAR(step.x(), std::cos(line.headingAt(s)), 5e-5);
      ASSERT_NEAR(step.y(), std::sin(line.headingAt(s)), 5e-5);
    }
  }
}

TEST(Polyline, GlobalProjectionIsTheClosestPointOfDenseSamples) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-6.0, 6.0);
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<Vector2d> v = randomLane(rng, 6);
    const Polyline line(v);
    std::vector<Vector2d> samples;
    for (double s = -15; s <= line.length() + 15; s += 0.002) samples.push_back(line.pointAt(s));
    for (int q = 0; q < 30; ++q) {
      const Vector2d p = line.pointAt(std::uniform_real_distribution<double>(0, line.length())(rng)) +
                         Vector2d(jitter(rng), jitter(rng));
      double brute = std::numeric_limits<double>::infinity();
      for (const Vector2d& x : samples) brute = std::min(brute, (p - x).norm());
      if (brute < 0.05) continue;  // the samples' spacing would dominate
      const PolylineProjection r = line.project(p);
      ASSERT_NEAR((p - r.point).norm(), brute, 2e-5);
      ASSERT_LE((p - r.point).norm(), brute + 1e-12);
    }
  }
}

// Long winding lanes (about 160 pieces, so the search's circles nest several
// levels deep, and the lane comes back near itself): the closest point, from
// near the lane and from far off it, where most circles are passed over.
TEST(Polyline, GlobalProjectionOnALongWindingLaneIsTheClosestPointOfDenseSamples) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 4; ++trial) {
    const Polyline line(randomLane(rng, 80));
    ASSERT_GT(line.pieceCount(), 100);
    std::vector<Vector2d> samples;
    for (double s = 0; s <= line.length(); s += 0.01) samples.push_back(line.pointAt(s));
    // The end segments extend without end, and a winding lane passes near those lines: the rays exactly.
    auto rayDistance = [&](double s_end, double sign, const Vector2d& p) {
      const Vector2d o = line.pointAt(s_end), d = sign * Vector2d(std::cos(line.headingAt(s_end)),
                                                                  std::sin(line.headingAt(s_end)));
      return (p - o - std::max(0.0, (p - o).dot(d)) * d).norm();
    };
    for (const double spread : {3.0, 40.0}) {
      std::uniform_real_distribution<double> jitter(-spread, spread);
      for (int q = 0; q < 25; ++q) {
        const Vector2d p = line.pointAt(std::uniform_real_distribution<double>(0, line.length())(rng)) +
                           Vector2d(jitter(rng), jitter(rng));
        double brute = std::numeric_limits<double>::infinity();
        for (const Vector2d& x : samples) brute = std::min(brute, (p - x).norm());
        brute = std::min({brute, rayDistance(0.0, -1.0, p), rayDistance(line.length(), 1.0, p)});
        if (brute < 0.1) continue;  // the samples' spacing would dominate
        const PolylineProjection r = line.project(p);
        ASSERT_NEAR((p - r.point).norm(), brute, 1e-4) << "trial " << trial << " query " << q;
        ASSERT_LE((p - r.point).norm(), brute + 1e-12);
      }
    }
  }
}

// A road edge (a long gentle curve of ~130 vertices, radius of curvature 200 m
// and more) seen from a car up to 15 m beside it, the hint a few metres off
// the closest point, as the road term's previous knot gives it: the closest
// point of dense samples, and exactly the whole-curve search's answer (the
// window's pieces passed over by their bounds are never the closest).
TEST(Polyline, HintedProjectionBesideARoadEdgeIsTheClosestPoint) {
  std::vector<Vector2d> points;
  for (double x = 0; x <= 400.0; x += 3.0) points.emplace_back(x, 8.0 * std::sin(x / 40.0));
  const Polyline line(points);
  std::vector<Vector2d> samples;
  for (double s = 0; s <= line.length(); s += 0.01) samples.push_back(line.pointAt(s));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> along(20.0, line.length() - 20.0), side(-15.0, 15.0), miss(-4.0, 4.0);
  for (int q = 0; q < 200; ++q) {
    const double s = along(rng), h = line.headingAt(s);
    const Vector2d p = line.pointAt(s) + side(rng) * Vector2d(-std::sin(h), std::cos(h));
    const PolylineProjection hinted = line.project(p, s + miss(rng)), whole = line.project(p);
    double brute = std::numeric_limits<double>::infinity();
    for (const Vector2d& x : samples) brute = std::min(brute, (p - x).norm());
    if (brute >= 0.1) ASSERT_NEAR((p - hinted.point).norm(), brute, 1e-4) << "query " << q;  // else the spacing
    ASSERT_EQ(hinted.piece, whole.piece) << "query " << q;
    ASSERT_EQ(hinted.s, whole.s) << "query " << q;
    ASSERT_EQ(hinted.lateral, whole.lateral) << "query " << q;
  }
}

// Central differences of f(p) at p.
template <class F>
Vector2d numericGradient(F f, const Vector2d& p, double h = 1e-6) {
  return Vector2d((f(p + Vector2d(h, 0)) - f(p - Vector2d(h, 0))) / (2 * h),
                  (f(p + Vector2d(0, h)) - f(p - Vector2d(0, h))) / (2 * h));
}

TEST(Polyline, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> offset(-1.5, 1.5);
  int on_arcs = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Polyline line(randomLane(rng, 7));
    for (int q = 0; q < 40; ++q) {
      const double s0 = std::uniform_real_distribution<double>(0, line.length())(rng);
      const Vector2d p = line.pointAt(s0) + offset(rng) * Vector2d(-std::sin(line.headingAt(s0)),
                                                                    std::cos(line.headingAt(s0)));
      if (std::abs(line.project(p, s0).lateral) > 0.8 * line.minRadius()) continue;
      const PolylineProjection r = line.project(p, s0);
      auto at = [&](const Vector2d& x) { return line.project(x, r.s); };
      // Finite differences only within one piece (heading and s kink where an arc meets a segment).
      const double h = 1e-5;
      bool same_piece = true;
      for (const Vector2d& d : {Vector2d(h, 0), Vector2d(-h, 0), Vector2d(0, h), Vector2d(0, -h)})
        same_piece = same_piece && at(p + d).piece == r.piece;
      if (!same_piece) continue;
      on_arcs += r.curvature != 0.0;
      const Vector2d g_lat = numericGradient([&](const Vector2d& x) { return at(x).lateral; }, p);
      const Vector2d g_head = numericGradient([&](const Vector2d& x) { return at(x).heading; }, p);
      const Vector2d g_s = numericGradient([&](const Vector2d& x) { return at(x).s; }, p);
      ASSERT_LT((g_lat - r.dlateral).norm(), 1e-6);
      ASSERT_LT((g_head - r.dheading).norm(), 1e-6);
      ASSERT_LT((g_s - r.ds).norm(), 1e-6);
      Eigen::Matrix2d h_lat, h_head, h_s;
      for (int c = 0; c < 2; ++c) {
        const Vector2d e = Vector2d::Unit(c) * h;
        const PolylineProjection plus = at(p + e), minus = at(p - e);
        h_lat.col(c) = (plus.dlateral - minus.dlateral) / (2 * h);
        h_head.col(c) = (plus.dheading - minus.dheading) / (2 * h);
        h_s.col(c) = (plus.ds - minus.ds) / (2 * h);
      }
      ASSERT_LT((h_lat - r.d2lateral).norm(), 1e-5 * std::max(1.0, r.d2lateral.norm()));
      ASSERT_LT((h_head - r.d2heading).norm(), 1e-5 * std::max(1.0, r.d2heading.norm()));
      ASSERT_LT((h_s - r.d2s).norm(), 1e-5 * std::max(1.0, r.d2s.norm()));
      ASSERT_LT((r.d2lateral - r.d2lateral.transpose()).norm(), 1e-12);
      ASSERT_LT((r.d2heading - r.d2heading.transpose()).norm(), 1e-12);
    }
  }
  EXPECT_GT(on_arcs, 50);  // the arcs' (curved) derivatives were checked, not only the segments'
}

// Largest change of a quantity between neighbouring points of a fine walk.
struct Jumps {
  double lateral = 0, heading = 0, lateral_gradient = 0;
};

Jumps walkAcrossTheCorner(const Polyline& line, double offset) {
  // Parallel to the corner's two legs at `offset`, through the corner region.
  Jumps j;
  PolylineProjection previous = line.project(Vector2d(0, offset));
  const double step = 1e-3;
  for (double x = step; x <= 40.0; x += step) {
    // (x, offset) until the corner, then up the second leg.
    const Vector2d p = x <= 20 - offset ? Vector2d(x, offset) : Vector2d(20 - offset, x - (20 - offset) + offset);
    const PolylineProjection r = line.project(p, previous.s);
    j.lateral = std::max(j.lateral, std::abs(r.lateral - previous.lateral));
    j.heading = std::max(j.heading, std::abs(r.heading - previous.heading));
    j.lateral_gradient = std::max(j.lateral_gradient, (r.dlateral - previous.dlateral).norm());
    previous = r;
  }
  return j;
}

TEST(Polyline, ValuesAndLateralGradientAreContinuousAcrossAVertex) {
  const std::vector<Vector2d> corner{Vector2d(0, 0), Vector2d(20, 0), Vector2d(20, 20)};
  const Jumps smooth = walkAcrossTheCorner(Polyline(corner), 1.0);
  // Steps of 1 mm: continuous quantities change by O(1 mm) per step.
  EXPECT_LT(smooth.lateral, 2e-3);
  EXPECT_LT(smooth.heading, 2e-3);
  EXPECT_LT(smooth.lateral_gradient, 2e-3);
  // Without the arc the heading and the normal jump by the full 90 degrees.
  PolylineOptions sharp;
  sharp.blend_radius = 0.0;
  const Jumps raw = walkAcrossTheCorner(Polyline(corner, sharp), 1.0);
  EXPECT_NEAR(raw.heading, M_PI / 2, 1e-9);
  EXPECT_GT(raw.lateral_gradient, 1.0);
}

TEST(Polyline, HintStaysOnItsLegOfAUTurn) {
  // Two legs 6 m apart joined by a half circle of radius 3 (sampled every 10 degrees).
  std::vector<Vector2d> v;
  for (int x = 0; x <= 30; x += 5) v.push_back(Vector2d(x, 0));
  for (int a = 10; a < 180; a += 10)
    v.push_back(Vector2d(30, 3) + 3.0 * Vector2d(std::sin(a * M_PI / 180), -std::cos(a * M_PI / 180)));
  for (int x = 30; x >= 0; x -= 5) v.push_back(Vector2d(x, 6));
  const Polyline lane(v);
  // A car on the first leg drifting left to 4 m (closer to the other leg):
  // from the hint it stays on its own leg; the global search jumps.
  double hint = 0.0;
  for (double x = 0; x <= 20; x += 0.5) {
    const Vector2d p(x, 4.0 * x / 20);
    const PolylineProjection r = lane.project(p, hint);
    ASSERT_NEAR(r.s, x, 1e-9);
    ASSERT_NEAR(r.lateral, p.y(), 1e-9);
    hint = r.s;
  }
  EXPECT_GT(lane.project(Vector2d(20, 4)).s, 40.0);  // what a search over all segments returns
}

TEST(Polyline, HintStaysOnItsPartOfALanePassingNearItself) {
  // A loop: east 40 m, north, west, then south back past the start, 2 m to its right.
  const Polyline lane({Vector2d(0, 0), Vector2d(40, 0), Vector2d(40, 30), Vector2d(-2, 30), Vector2d(-2, -20)});
  // A point near the start, seen from the hint at the start: the first segment.
  const PolylineProjection start = lane.project(Vector2d(-1.5, 0.5), 0.0);
  EXPECT_LT(start.s, 0.0);
  EXPECT_NEAR(start.lateral, 0.5, 1e-12);
  // Seen from a hint on the last leg: the last leg.
  const double last_leg = lane.length() - 20;  // where the last leg crosses y = 0
  const PolylineProjection later = lane.project(Vector2d(-1.5, 0.5), last_leg);
  EXPECT_NEAR(later.s, last_leg - 0.5, 1e-9);
  EXPECT_NEAR(later.lateral, 0.5, 1e-9);  // heading south, east is left
  // A car driving the loop 1 m left of it: s grows monotonically all the way round.
  double hint = 0.0, previous = -1.0;
  for (double s = 0; s < lane.length(); s += 0.25) {
    const Vector2d p = lane.pointAt(s) + Vector2d(-std::sin(lane.headingAt(s)), std::cos(lane.headingAt(s)));
    const PolylineProjection r = lane.project(p, hint);
    ASSERT_GT(r.s, previous) << s;
    ASSERT_NEAR(r.lateral, 1.0, 1e-6) << s;
    previous = hint = r.s;
  }
}

TEST(Polyline, DenseNearlyCollinearPointsAreSimplified) {
  // 2 mm spacing with 1 mm of noise (as in recorded maps): without
  // simplification the arcs would be centimetres.
  std::vector<Vector2d> v;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(-0.001, 0.001);
  for (int i = 0; i <= 5000; ++i) v.push_back(Vector2d(0.002 * i, noise(rng)));
  const Polyline simplified(v);
  EXPECT_LT(simplified.vertices().size(), 10u);
  EXPECT_GT(simplified.minRadius(), 10.0 - 1e-9);
  PolylineOptions keep_all;
  keep_all.simplify_tolerance = 0.0;
  EXPECT_LT(Polyline(v, keep_all).minRadius(), 0.1);
}

}  // namespace
}  // namespace pilqr
