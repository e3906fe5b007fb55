// SPDX-License-Identifier: BSD-3-Clause
// Polygon: construction errors, orientation and area, point inside against an
// analytic L shape, signed distance against dense boundary samples, its
// gradient and Hessian against finite differences, and the documented kink.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "pilqr/shapes/polygon.hpp"

namespace pilqr {
namespace {

using Eigen::Vector2d;

std::string polygonError(std::vector<Vector2d> points) {
  try {
    Polygon polygon(std::move(points));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// The L: [0,4]x[0,1] united with [0,1]x[0,3], clockwise on purpose.
std::vector<Vector2d> lShape() {
  return {Vector2d(0, 0), Vector2d(0, 3), Vector2d(1, 3), Vector2d(1, 1), Vector2d(4, 1), Vector2d(4, 0)};
}
bool inL(const Vector2d& p) {
  auto in = [&](double x0, double x1, double y0, double y1) {
    return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1;
  };
  return in(0, 4, 0, 1) || in(0, 1, 0, 3);
}

TEST(Polygon, RejectsDegenerateAndSelfCrossingOutlines) {
  EXPECT_NE(polygonError({Vector2d(0, 0), Vector2d(1, 0)}).find("at least 3"), std::string::npos);
  EXPECT_NE(polygonError({Vector2d(0, 0), Vector2d(1, 0), Vector2d(1, 0), Vector2d(0, 1)})
                .find("point 2 repeats point 1"),
            std::string::npos);
  EXPECT_NE(polygonError({Vector2d(0, 0), Vector2d(INFINITY, 0), Vector2d(0, 1)}).find("point 1 is not finite"),
            std::string::npos);
  EXPECT_NE(polygonError({Vector2d(0, 0), Vector2d(1, 1), Vector2d(2, 2)}).find("not a simple polygon"),
            std::string::npos);
  EXPECT_NE(polygonError({Vector2d(0, 0), Vector2d(2, 2), Vector2d(2, 0), Vector2d(0, 2)})
                .find("edge 0 (points 0-1) meets edge 2 (points 2-3)"),
            std::string::npos);  // a bow tie
  EXPECT_EQ(polygonError(lShape()), "");
  // A closing point equal to the first is not a repeat.
  std::vector<Vector2d> closed = lShape();
  closed.push_back(closed.front());
  EXPECT_EQ(Polygon(closed).vertices().size(), 6u);
}

TEST(Polygon, CounterClockwiseWithItsArea) {
  const Polygon l(lShape());
  EXPECT_DOUBLE_EQ(l.area(), 6.0);
  double twice = 0;
  const auto& v = l.vertices();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vector2d &a = v[i], &b = v[(i + 1) % v.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_DOUBLE_EQ(twice / 2, 6.0);  // positive: counter-clockwise
}

TEST(Polygon, ContainsMatchesTheAnalyticShape) {
  const Polygon l(lShape());
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> x(-1, 5), y(-1, 4);
  for (int i = 0; i < 5000; ++i) {
    const Vector2d p(x(rng), y(rng));
    ASSERT_EQ(l.contains(p), inL(p)) << p.transpose();
    ASSERT_EQ(insideRing(l.vertices(), p), inL(p)) << p.transpose();
  }
  EXPECT_TRUE(l.contains(Vector2d(2, 1)));  // on the boundary
}

TEST(Polygon, SignedDistanceMatchesDenseBoundarySamples) {
  const Polygon l(lShape());
  std::vector<Vector2d> samples;
  const auto& v = l.vertices();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 4000; ++k) samples.push_back(v[i] + (v[(i + 1) % v.size()] - v[i]) * (k / 4000.0));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> x(-2, 6), y(-2, 5);
  for (int i = 0; i < 400; ++i) {
    const Vector2d p(x(rng), y(rng));
    double brute = std::numeric_limits<double>::infinity();
    for (const Vector2d& q : samples) brute = std::min(brute, (p - q).norm());
    const PolygonDistance d = l.signedDistance(p);
    ASSERT_NEAR(std::abs(d.value), brute, 6e-4) << p.transpose();
    ASSERT_EQ(d.value < 0, inL(p) && brute > 1e-9) << p.transpose();
    ASSERT_NEAR((p - d.closest).norm(), std::abs(d.value), 1e-12);
    ASSERT_NEAR(distanceToRing(l.vertices(), p), std::abs(d.value), 1e-12);
  }
}

TEST(Polygon, GradientAndHessianMatchFiniteDifferencesOffTheMedialAxis) {
  const Polygon l(lShape());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-2, 6), y(-2, 5);
  const double h = 1e-6;
  int at_vertices = 0, checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vector2d p(x(rng), y(rng));
    const PolygonDistance d = l.signedDistance(p);
    if (std::abs(d.value) < 1e-3) continue;
    // Same closest feature on all four sides: not on the medial axis.
    bool same = true;
    for (const Vector2d& e : {Vector2d(h, 0), Vector2d(-h, 0), Vector2d(0, h), Vector2d(0, -h)}) {
      const PolygonDistance o = l.signedDistance(p + e);
      same = same && o.edge == d.edge && o.at_vertex == d.at_vertex;
    }
    if (!same) continue;
    ++checked;
    at_vertices += d.at_vertex;
    Vector2d g;
    Eigen::Matrix2d hessian;
    for (int c = 0; c < 2; ++c) {
      const Vector2d e = Vector2d::Unit(c) * h;
      const PolygonDistance plus = l.signedDistance(p + e), minus = l.signedDistance(p - e);
      g(c) = (plus.value - minus.value) / (2 * h);
      hessian.col(c) = (plus.gradient - minus.gradient) / (2 * h);
    }
    ASSERT_LT((g - d.gradient).norm(), 1e-6) << p.transpose();
    ASSERT_NEAR(d.gradient.norm(), 1.0, 1e-12);
    ASSERT_LT((hessian - d.hessian).norm(), 1e-4 * std::max(1.0, d.hessian.norm())) << p.transpose();
  }
  EXPECT_GT(checked, 1500);
  EXPECT_GT(at_vertices, 100);  // the vertex (curved) case was checked, not only the edges
}

TEST(Polygon, GradientJumpsOnlyAcrossTheMedialAxis) {
  // Inside the unit square the diagonal is on the medial axis: the nearest
  // edge, and so the gradient, switches there; the value does not jump.
  const Polygon square({Vector2d(0, 0), Vector2d(1, 0), Vector2d(1, 1), Vector2d(0, 1)});
  const PolygonDistance below = square.signedDistance(Vector2d(0.3, 0.3 - 1e-9));
  const PolygonDistance above = square.signedDistance(Vector2d(0.3, 0.3 + 1e-9));
  EXPECT_NEAR(below.value, above.value, 2e-9);
  EXPECT_NEAR((below.gradient - above.gradient).norm(), std::sqrt(2.0), 1e-9);
  // Outside a convex polygon there is none: round a corner, at 0.5 from it,
  // the gradient turns continuously from the edge's normal to the other's.
  auto around = [](double angle) -> Vector2d { return Vector2d(1, 0) + 0.5 * Vector2d(std::cos(angle), std::sin(angle)); };
  double largest_change = 0;
  Vector2d previous = square.signedDistance(around(M_PI / 3)).gradient;
  for (double a = M_PI / 3; a >= -5 * M_PI / 6; a -= 1e-4) {
    const Vector2d g = square.signedDistance(around(a)).gradient;
    largest_change = std::max(largest_change, (g - previous).norm());
    previous = g;
  }
  EXPECT_NEAR((previous - Vector2d(0, -1)).norm(), 0, 1e-12);  // below the square: straight down
  EXPECT_LT(largest_change, 1e-3);
}

}  // namespace
}  // namespace pilqr
