#include "yaml_fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pilqr::yaml_fields {
namespace {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string kindOf(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Null: return "empty";
    case YAML::NodeType::Scalar: return "'" + node.Scalar() + "'";
    default: return "undefined";
  }
}

}  // namespace

std::string closestName(const std::string& word, const std::set<std::string>& names) {
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& name : names) {
    const std::size_t d = editDistance(word, name);
    if (d < best_distance) {
      best_distance = d;
      best = name;
    }
  }
  return best_distance <= std::max<std::size_t>(2, word.size() / 3) ? best : "";
}

void Field::fail(const std::string& message) const { throw InputError(*source, line(), path, message); }

Field Field::child(const std::string& key) const {
  requireMap();
  if (!node[key]) fail("missing required field '" + key + "'");
  return Field{node[key], path.empty() ? key : path + "." + key, source};
}

Field Field::element(std::size_t index) const {
  return Field{node[index], path + "[" + std::to_string(index) + "]", source};
}

void Field::requireMap() const {
  if (!node.IsMap()) fail("expected a mapping, got " + kindOf(node));
}

void Field::requireSequence() const {
  if (!node.IsSequence()) fail("expected a list, got " + kindOf(node));
}

void Field::rejectUnknownKeys(const std::set<std::string>& allowed) const {
  requireMap();
  for (const auto& entry : node) {
    const std::string key = entry.first.Scalar();
    if (allowed.count(key)) continue;
    const std::string hint = closestName(key, allowed);
    Field where{entry.first, path.empty() ? key : path + "." + key, source};
    where.fail("unknown field '" + key + "'" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
  }
}

std::string Field::asString() const {
  if (!node.IsScalar()) fail("expected a string, got " + kindOf(node));
  return node.Scalar();
}

double Field::asNumber() const {
  if (!node.IsScalar()) fail("expected a number, got " + kindOf(node));
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value)) fail("expected a number, got '" + node.Scalar() + "'");
  if (!std::isfinite(value)) fail("must be a finite number, got '" + node.Scalar() + "'");
  return value;
}

int Field::asInteger() const {
  const double value = asNumber();
  if (value != std::floor(value) || std::abs(value) > 2e9)
    fail("expected an integer, got '" + node.Scalar() + "'");
  return static_cast<int>(value);
}

Vector Field::asVector() const {
  requireSequence();
  Vector v(static_cast<Eigen::Index>(node.size()));
  for (std::size_t i = 0; i < node.size(); ++i) v(static_cast<Eigen::Index>(i)) = element(i).asNumber();
  return v;
}

Matrix Field::asSquareMatrix(int dim) const {
  requireSequence();
  const std::string size = std::to_string(dim);
  if (static_cast<int>(node.size()) != dim)
    fail("expected " + size + " diagonal entries or " + size + " rows of " + size + ", got " +
         std::to_string(node.size()) + " entries");
  if (dim > 0 && node[0].IsSequence()) {
    Matrix M(dim, dim);
    for (int r = 0; r < dim; ++r) {
      const Field row = element(r);
      const Vector values = row.asVector();
      if (values.size() != dim)
        row.fail("row has " + std::to_string(values.size()) + " entries, expected " + size);
      M.row(r) = values.transpose();
    }
    return M;
  }
  return asVector().asDiagonal();
}

}  // namespace pilqr::yaml_fields
