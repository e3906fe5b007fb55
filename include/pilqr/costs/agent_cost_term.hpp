// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// One term of an agent's own cost: a function of that agent's state x (nx)
// and control u (nu) at the stage knots k = 0..K-1 (the objective scales
// those by dt), and optionally of x at the terminal knot K. The model/data
// split of crocoddyl's cost models: a term is immutable and shared by every
// copy of a game; per-solve scratch lives in the TermData it creates.
//
// A new term is one file (a class deriving from AgentCostTerm and a factory
// from TermArguments) plus one line in src/costs/cost_registry.cpp
// (docs/extending.md); the objective, every solver and certificate, the
// scenario loader and the Python package then know it.
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pilqr/core/types.hpp"
#include "pilqr/costs/agent_route.hpp"
#include "pilqr/dynamics/registry.hpp"

namespace pilqr {

// Scratch a term keeps between calls of one solve (e.g. a lane term's
// progress along its lane at each knot, the start of the next projection).
struct TermData {
  virtual ~TermData() = default;
};

// A parameter of a term by name (a limit, a weight, a nominal speed), which
// sensitivities and `pilqr fit` read and replace.
struct TermParameter {
  std::string name;
  Vector value;
  // The smallest valid value of every entry (a weight: 0), so that a fit
  // steps inside the range instead of being refused by withParameter.
  double lower = -std::numeric_limits<double>::infinity();
  // A typical entry's size in its units: a fit's steps and its prior's
  // default width are relative to max(scale, |value|). 1 suits metres, m/s
  // and weights, not a driver's accelerations (m/s^2: several).
  double scale = 1.0;
};

// Where a term is evaluated.
struct TermKnot {
  int k = 0;              // 0..K
  bool terminal = false;  // k == K: u is empty
};

// The agent a factory builds a term for.
struct AgentTermContext {
  int state_dim = 0;
  int control_dim = 0;
  int position_dim = 2;
  double dt = 0.1;
  int horizon = 0;
  std::string dynamics;  // the registry's name ("unicycle", "bicycle", ...)
  ModelParams params;    // the model's parameters, defaults filled in (a bicycle's wheelbase)
  std::shared_ptr<const AgentRoute> route;  // the scenario's `route:` of the agent; null when none
};

// One agent's derivative blocks at one knot (Eigen Refs into the caller's
// storage), into which a term adds. Both Hessian models are filled: the
// exact one and a positive semidefinite (Gauss-Newton) one, between which
// the solvers choose per backward pass.
struct AgentDerivatives {
  VectorRef lx;      // nx
  VectorRef lu;      // nu (empty at the terminal knot)
  MatrixRef lxx;     // nx x nx
  MatrixRef luu;     // nu x nu
  MatrixRef lux;     // nu x nx
  MatrixRef lxx_gn;  // the Gauss-Newton model of the same three blocks
  MatrixRef luu_gn;
  MatrixRef lux_gn;
};

class AgentCostTerm {
 public:
  virtual ~AgentCostTerm() = default;

  // The scenario's `type:` (the registry's name for it).
  virtual std::string_view type() const = 0;
  virtual bool hasStage() const { return true; }
  virtual bool hasTerminal() const { return false; }
  // The Hessian is constant and positive semidefinite (a quadratic form):
  // addDerivatives then adds the gradient only, and the objective adds
  // addConstantHessian once per backward step instead of storing it per knot.
  virtual bool constantHessian() const { return false; }
  virtual std::unique_ptr<TermData> createData(int /*horizon*/) const { return nullptr; }

  virtual double value(const TermKnot& knot, const ConstVectorRef& x, const ConstVectorRef& u, TermData* data) const = 0;
  // Adds scale * the gradient and both Hessian models (only the gradient
  // when constantHessian()).
  virtual void addDerivatives(const TermKnot& knot, const ConstVectorRef& x, const ConstVectorRef& u, double scale,
                              AgentDerivatives& out, TermData* data) const = 0;
  // constantHessian() terms: adds scale * the stage (terminal: terminal knot's) Hessian.
  virtual void addConstantHessian(bool /*terminal*/, double /*scale*/, MatrixRef /*lxx*/, MatrixRef /*luu*/) const {}

  virtual std::vector<TermParameter> parameters() const { return {}; }
  // A copy with one parameter replaced (std::invalid_argument for an
  // unknown name or a value of the wrong size or range).
  virtual std::shared_ptr<const AgentCostTerm> withParameter(const std::string& name, const Vector& value) const;
};

using AgentCostTermPtr = std::shared_ptr<const AgentCostTerm>;

}  // namespace pilqr
