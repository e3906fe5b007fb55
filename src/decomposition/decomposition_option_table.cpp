// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/decomposition/decomposition_option_table.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pilqr {
namespace {

using Decomp = DecompositionOptions;
constexpr double kNoDecompositionMinimum = -1e308;

std::string expectedDecompositionValue(const DecompositionOptionSpec& spec, bool integer) {
  const char* noun = integer ? "integer" : "number";
  std::ostringstream out;
  if (spec.minimum <= kNoDecompositionMinimum)
    out << (integer ? "an integer" : "a finite number");
  else if (spec.minimum == 0)
    out << (spec.minimum_excluded ? "a positive " : "a non-negative ") << noun;
  else
    out << (integer ? "an integer " : "a number ") << (spec.minimum_excluded ? "> " : ">= ") << spec.minimum;
  if (spec.infinity_accepted) out << " (inf: no limit)";
  return out.str();
}

}  // namespace

const std::vector<DecompositionOptionSpec>& decompositionOptionTable() {
  // name, minimum, minimum excluded, infinity accepted, member
  static const std::vector<DecompositionOptionSpec> table = {
      {"threads", kNoDecompositionMinimum, false, false, &Decomp::threads},  // <= 0: every core
      {"min_agents", kNoDecompositionMinimum, false, false, &Decomp::min_agents},
      // Negative would leave pairs within d_prox in different components.
      {"margin_fraction", 0, false, false, &Decomp::margin_fraction},
      {"max_rounds", 1, false, false, &Decomp::max_rounds},
      {"max_gains_bytes", 0, false, true, &Decomp::max_gains_bytes},
      {"max_component_agents", kNoDecompositionMinimum, false, false, &Decomp::max_component_agents},  // <= 0: no cap
      {"gauss_seidel_radius_factor", 0, true, false, &Decomp::gauss_seidel_radius_factor},
  };
  return table;
}

void validateDecompositionOptions(const DecompositionOptions& options) {
  for (const auto& spec : decompositionOptionTable()) {
    const bool integer = std::holds_alternative<int Decomp::*>(spec.member);
    const double value = std::visit([&](auto member) { return static_cast<double>(options.*member); }, spec.member);
    const bool finite = std::isfinite(value) || (spec.infinity_accepted && value > 0);
    if (finite && (spec.minimum_excluded ? value > spec.minimum : value >= spec.minimum)) continue;
    std::ostringstream got;
    got << value;
    throw std::invalid_argument("decomposition option " + std::string(spec.name) + ": expected " +
                                expectedDecompositionValue(spec, integer) + ", got " + got.str());
  }
  // The sweeps' threads are set by the decomposition, so any value there is fine.
  DecentralizedOptions sweeps = options.gauss_seidel;
  sweeps.threads = 1;
  if (const std::string problem = decentralizedOptionProblem(sweeps); !problem.empty())
    throw std::invalid_argument("decomposition option gauss_seidel." + problem);
}

}  // namespace pilqr
