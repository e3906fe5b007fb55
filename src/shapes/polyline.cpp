// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/shapes/polyline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace pilqr {
namespace {

constexpr double kPolylineMinSpacing = 1e-6;            // m: closer consecutive points are "repeated"
constexpr double kPolylineMaxTurn = 179.0 * M_PI / 180;  // rad: a sharper turn is a spike, not a lane
constexpr double kPolylineStraight = 1e-12;              // rad: no arc for a smaller turn
constexpr double kPolylineTiny = 1e-12;                  // m

double wrapPolylineAngle(double a) { return std::remainder(a, 2.0 * M_PI); }
Eigen::Vector2d leftNormalOf(const Eigen::Vector2d& t) { return {-t.y(), t.x()}; }
Eigen::Vector2d unitOfHeading(double heading) { return {std::cos(heading), std::sin(heading)}; }

std::string formatLength(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

void validatePolylinePoints(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 2)
    throw std::invalid_argument("a polyline needs at least 2 points, got " + std::to_string(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite()) throw std::invalid_argument("point " + std::to_string(i) + " is not finite");
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const double gap = (points[i + 1] - points[i]).norm();
    if (gap < kPolylineMinSpacing)
      throw std::invalid_argument("point " + std::to_string(i + 1) + " repeats point " + std::to_string(i) +
                                  " (" + formatLength(gap) + " m apart; consecutive points must differ by at least 1e-06 m)");
  }
  for (std::size_t i = 1; i + 1 < points.size(); ++i) {
    const Eigen::Vector2d a = points[i] - points[i - 1], b = points[i + 1] - points[i];
    const double turn = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    if (std::abs(turn) > kPolylineMaxTurn)
      throw std::invalid_argument("the polyline turns back by " + formatLength(std::abs(turn) * 180 / M_PI) +
                                  " degrees at point " + std::to_string(i) + " (a spike; at most 179 degrees)");
  }
}

double pointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// Douglas-Peucker: keeps the points farther than `tolerance` from the chord of
// the kept points around them (iteratively, no recursion depth to worry about).
std::vector<Eigen::Vector2d> simplifyPolyline(const std::vector<Eigen::Vector2d>& points, double tolerance) {
  if (!(tolerance > 0.0) || points.size() <= 2) return points;
  std::vector<char> keep(points.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, points.size() - 1}};
  while (!stack.empty()) {
    const auto [first, last] = stack.back();
    stack.pop_back();
    double worst = -1.0;
    std::size_t at = first;
    for (std::size_t i = first + 1; i < last; ++i) {
      const double d = pointSegmentDistance(points[i], points[first], points[last]);
      if (d > worst) worst = d, at = i;
    }
    if (worst > tolerance) {
      keep[at] = 1;
      stack.push_back({first, at});
      stack.push_back({at, last});
    }
  }
  std::vector<Eigen::Vector2d> kept;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (keep[i]) kept.push_back(points[i]);
  return kept;
}

}  // namespace

Polyline::Polyline(std::vector<Eigen::Vector2d> points, PolylineOptions options) {
  validatePolylinePoints(points);
  if (!(options.blend_radius >= 0.0) || !std::isfinite(options.blend_radius))
    throw std::invalid_argument("blend_radius must be a finite number >= 0, got " + formatLength(options.blend_radius));
  vertices_ = simplifyPolyline(points, options.simplify_tolerance);
  const int n = static_cast<int>(vertices_.size());

  std::vector<double> seg_length(n - 1), seg_heading(n - 1);
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d d = vertices_[i + 1] - vertices_[i];
    seg_length[i] = d.norm();
    seg_heading[i] = std::atan2(d.y(), d.x());
  }
  // Turn and tangent length per interior vertex (0 at the two ends).
  std::vector<double> turn(n, 0.0), tangent_length(n, 0.0);
  for (int i = 1; i + 1 < n; ++i) {
    turn[i] = wrapPolylineAngle(seg_heading[i] - seg_heading[i - 1]);
    if (std::abs(turn[i]) < kPolylineStraight) continue;
    tangent_length[i] = std::min({options.blend_radius * std::tan(std::abs(turn[i]) / 2), seg_length[i - 1] / 2,
                                  seg_length[i] / 2});
  }

  min_radius_ = std::numeric_limits<double>::infinity();
  double s = 0.0, heading = seg_heading[0];
  auto addSegment = [&](const Eigen::Vector2d& from, double len) {
    if (len <= kPolylineTiny && !pieces_.empty()) return;  // two arcs that touch
    Piece piece;
    piece.s0 = s;
    piece.length = len;
    piece.start = from;
    piece.heading0 = heading;
    pieces_.push_back(piece);
    s += len;
  };
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d t = unitOfHeading(seg_heading[i]);
    const Eigen::Vector2d from = vertices_[i] + tangent_length[i] * t;
    const double len = seg_length[i] - tangent_length[i] - tangent_length[i + 1];
    addSegment(from, std::max(len, 0.0));
    const int v = i + 1;
    if (v == n - 1 || tangent_length[v] <= 0.0) {
      heading += (v < n - 1) ? turn[v] : 0.0;
      continue;
    }
    // The arc at vertex v: from T before it on segment i to T after it on segment v.
    const double phi = turn[v], radius = tangent_length[v] / std::tan(std::abs(phi) / 2);
    const double sigma = phi > 0 ? 1.0 : -1.0;
    Piece arc;
    arc.s0 = s;
    arc.length = radius * std::abs(phi);
    arc.start = vertices_[v] - tangent_length[v] * t;
    arc.heading0 = heading;
    arc.kappa = sigma / radius;
    arc.radius = radius;
    arc.center = arc.start + sigma * radius * leftNormalOf(t);
    const Eigen::Vector2d r0 = arc.start - arc.center;
    arc.angle0 = std::atan2(r0.y(), r0.x());
    pieces_.push_back(arc);
    s += arc.length;
    heading += phi;
    min_radius_ = std::min(min_radius_, radius);
  }
  length_ = s;
  for (int i = 0; i < pieceCount(); ++i) {
    Piece& piece = pieces_[i];
    Eigen::Vector2d tangent;
    if (piece.kappa == 0.0) piece.direction = unitOfHeading(piece.heading0);
    pointAndTangent(i, piece.length / 2, piece.middle, tangent);
    pointAndTangent(i, 0.0, piece.first, tangent);
    pointAndTangent(i, piece.length, piece.last, tangent);
  }
  for (int first = 0; first < pieceCount(); first += kChunkPieces) {
    Chunk chunk;
    chunk.first = first;
    chunk.end = std::min(first + kChunkPieces, pieceCount());
    Eigen::Vector2d lo = pieces_[first].middle, hi = lo;
    for (int i = first; i < chunk.end; ++i) lo = lo.cwiseMin(pieces_[i].middle), hi = hi.cwiseMax(pieces_[i].middle);
    chunk.centre = 0.5 * (lo + hi);
    for (int i = first; i < chunk.end; ++i)
      chunk.radius = std::max(chunk.radius, (pieces_[i].middle - chunk.centre).norm() + pieces_[i].length / 2);
    chunk.radius *= 1.0 + 1e-12;
    chunk.radius += 1e-12;
    chunk.skippable = first > 0 && chunk.end < pieceCount();
    chunks_.push_back(chunk);
  }
}

int Polyline::pieceAt(double s) const {
  // The last piece starting at or before s (the first one for s < 0).
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), s, [](double v, const Piece& p) { return v < p.s0; });
  return it == pieces_.begin() ? 0 : static_cast<int>(it - pieces_.begin()) - 1;
}

void Polyline::pointAndTangent(int index, double u, Eigen::Vector2d& point, Eigen::Vector2d& tangent) const {
  const Piece& piece = pieces_[index];
  if (piece.kappa == 0.0) {
    tangent = piece.direction;
    point = piece.start + u * tangent;
    return;
  }
  const double sigma = piece.kappa > 0 ? 1.0 : -1.0;
  const double angle = piece.angle0 + sigma * u / piece.radius;
  point = piece.center + piece.radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  tangent = unitOfHeading(piece.heading0 + piece.kappa * u);
}

Eigen::Vector2d Polyline::pointOn(int index, double u) const {
  const Piece& piece = pieces_[index];
  if (piece.kappa == 0.0) return piece.start + u * piece.direction;
  const double sigma = piece.kappa > 0 ? 1.0 : -1.0;
  const double angle = piece.angle0 + sigma * u / piece.radius;
  return piece.center + piece.radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
}

Eigen::Vector2d Polyline::pointAt(double s) const {
  const int i = pieceAt(s);
  Eigen::Vector2d point, tangent;
  pointAndTangent(i, s - pieces_[i].s0, point, tangent);
  return point;
}

double Polyline::headingAt(double s) const {
  const int i = pieceAt(s);
  const Piece& piece = pieces_[i];
  return piece.heading0 + piece.kappa * std::clamp(s - piece.s0, 0.0, piece.length);
}

double Polyline::curvatureAt(double s) const {
  const Piece& piece = pieces_[pieceAt(s)];
  return (s < piece.s0 || s > piece.s0 + piece.length) ? 0.0 : piece.kappa;
}

Polyline::Foot Polyline::footOn(int index, const Eigen::Vector2d& p) const {
  const Piece& piece = pieces_[index];
  const bool first = index == 0, last = index + 1 == static_cast<int>(pieces_.size());
  Foot foot;
  if (piece.kappa == 0.0) {
    const double u = (p - piece.start).dot(piece.direction);
    // The end pieces extend beyond the polyline's ends.
    const double lo = first ? -std::numeric_limits<double>::infinity() : 0.0;
    const double hi = last ? std::numeric_limits<double>::infinity() : piece.length;
    foot.u = std::clamp(u, lo, hi);
    foot.clamp = u < lo ? Clamp::kBelow : (u > hi ? Clamp::kAbove : Clamp::kInside);
    return foot;
  }
  const Eigen::Vector2d w = p - piece.center;
  if (w.norm() < kPolylineTiny) {  // the centre: every point of the arc is as close
    foot.u = piece.length / 2;
    return foot;
  }
  const double sigma = piece.kappa > 0 ? 1.0 : -1.0;
  const double progressed = sigma * wrapPolylineAngle(std::atan2(w.y(), w.x()) - piece.angle0);  // along the arc
  const double sweep = piece.length / piece.radius;
  if (progressed >= 0.0 && progressed <= sweep) {
    foot.u = progressed * piece.radius;
    return foot;
  }
  // Outside the arc's angles: the nearer end.
  if ((p - piece.first).squaredNorm() <= (p - piece.last).squaredNorm()) {
    foot.u = 0.0;
    foot.clamp = Clamp::kBelow;
  } else {
    foot.u = piece.length;
    foot.clamp = Clamp::kAbove;
  }
  return foot;
}

PolylineProjection Polyline::finish(int index, double u, const Eigen::Vector2d& p) const {
  const Piece& piece = pieces_[index];
  PolylineProjection r;
  r.piece = index;
  pointAndTangent(index, u, r.point, r.tangent);
  r.normal = leftNormalOf(r.tangent);
  r.s = piece.s0 + u;
  r.heading = piece.heading0 + piece.kappa * u;
  r.curvature = piece.kappa;
  r.lateral = (p - r.point).dot(r.normal);
  const Eigen::Vector2d& t = r.tangent;
  const Eigen::Vector2d& n = r.normal;
  // With the closest point at s: (p - c(s)) . t(s) = 0, so ds/dp = t / a with
  // a = 1 - kappa d; dd/dp = n; theta = theta(s). Differentiating once more
  // (dt/ds = kappa n, dn/ds = -kappa t, dkappa/ds = 0 on a piece):
  const double kappa = piece.kappa, a = 1.0 - kappa * r.lateral;
  r.ds = t / a;
  r.dlateral = n;
  r.dheading = kappa * t / a;
  const Eigen::Matrix2d sym = t * n.transpose() + n * t.transpose();
  r.d2lateral = -kappa / a * t * t.transpose();
  r.d2s = kappa / (a * a) * sym;
  r.d2heading = kappa * kappa / (a * a) * sym;
  return r;
}

PolylineProjection Polyline::project(const Eigen::Vector2d& p) const {
  const int n = pieceCount();
  // A near piece first, so that the bounds below skip nearly everything else (in index order the first pieces of
  // a long route, far away, skipped none): the piece whose middle is nearest, in the chunk nearest by its bound.
  // Which piece seeds the search changes only how much is skipped: every piece that could be the closest is
  // still compared, in index order, so the result is that of a scan over all pieces.
  const Chunk* near = &chunks_.front();
  double near_bound = std::numeric_limits<double>::infinity();
  for (const Chunk& c : chunks_)
    if (const double b = (p - c.centre).norm() - c.radius; b < near_bound) near_bound = b, near = &c;
  int seed = near->first;
  double seed_d2 = std::numeric_limits<double>::infinity();
  for (int i = near->first; i < near->end; ++i)
    if (const double d2 = (p - pieces_[i].middle).squaredNorm(); d2 < seed_d2) seed_d2 = d2, seed = i;
  const Foot seed_foot = footOn(seed, p);
  int best = seed;
  double best_u = seed_foot.u, best_d2 = (p - pointOn(seed, seed_foot.u)).squaredNorm(), best_d = std::sqrt(best_d2);
  for (const Chunk& c : chunks_) {
    if (chunkBeyond(c, p, best_d)) continue;
    for (int i = c.first; i < c.end; ++i) {
      if (i == seed) continue;
      // Piece i is no closer than |p - middle| - length / 2 (the end pieces extend without end: never skipped).
      const double reach = pieces_[i].length / 2 + best_d;
      if (i > 0 && i + 1 < n && (p - pieces_[i].middle).squaredNorm() > reach * reach) continue;
      const Foot foot = footOn(i, p);
      const double d2 = (p - pointOn(i, foot.u)).squaredNorm();
      // Ties go to the lower index, as a scan in index order gives them.
      if (d2 < best_d2 || (d2 == best_d2 && i < best)) best_d2 = d2, best_d = std::sqrt(d2), best = i, best_u = foot.u;
    }
  }
  return finish(best, best_u, p);
}

PolylineProjection Polyline::project(const Eigen::Vector2d& p, double s_hint) const {
  if (!std::isfinite(s_hint)) return project(p);
  int i = pieceAt(s_hint), direction_taken = 0;
  const int last = pieceCount() - 1;
  Foot foot;
  for (;;) {
    foot = footOn(i, p);
    if (foot.clamp == Clamp::kAbove && i < last && direction_taken >= 0) {
      ++i, direction_taken = 1;
    } else if (foot.clamp == Clamp::kBelow && i > 0 && direction_taken <= 0) {
      --i, direction_taken = -1;
    } else {
      break;
    }
  }
  // The descent stops at a local minimum of the distance. On the inside of a
  // bend sharper than the point's offset another piece within arc length
  // 2 * distance may be closer (the raw corner of an unsmoothed polyline): take
  // the closest within that window, which a curve returning from further away
  // (the other leg of a U-turn) is not in.
  double best_d2 = (p - pointOn(i, foot.u)).squaredNorm();
  const double s_found = pieces_[i].s0 + foot.u, window = 2.0 * std::sqrt(best_d2);
  int best = i;
  double best_u = foot.u;
  auto consider = [&](int j) {
    // As in the whole-curve search: a piece whose every point is further than the best so far is skipped (a road
    // edge 15 m across a highway has a window of 60 m, dozens of pieces, nearly all of them this far; the end
    // pieces extend without end and are never skipped).
    const double reach = pieces_[j].length / 2 + std::sqrt(best_d2);
    if (j > 0 && j < last && (p - pieces_[j].middle).squaredNorm() > reach * reach * (1.0 + 1e-12)) return;
    const Foot f = footOn(j, p);
    const double d2 = (p - pointOn(j, f.u)).squaredNorm();
    if (d2 < best_d2) best_d2 = d2, best = j, best_u = f.u;
  };
  // Whole chunks beyond the best so far are stepped over (their pieces would each be skipped).
  for (int j = i - 1; j >= 0 && pieces_[j].s0 + pieces_[j].length >= s_found - window; --j) {
    const Chunk& c = chunks_[j / kChunkPieces];
    if (j == c.end - 1 && chunkBeyond(c, p, std::sqrt(best_d2))) {
      j = c.first;
      continue;
    }
    consider(j);
  }
  for (int j = i + 1; j <= last && pieces_[j].s0 <= s_found + window; ++j) {
    const Chunk& c = chunks_[j / kChunkPieces];
    if (j == c.first && chunkBeyond(c, p, std::sqrt(best_d2))) {
      j = c.end - 1;
      continue;
    }
    consider(j);
  }
  return finish(best, best_u, p);
}

}  // namespace pilqr
