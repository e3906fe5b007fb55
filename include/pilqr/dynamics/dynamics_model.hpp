#pragma once
// One agent's continuous-time dynamics x' = f(x, u). Models are immutable and
// shareable between threads; every scratch buffer lives in the caller's data.
#include <string_view>

#include "pilqr/types.hpp"

namespace pilqr {

class DynamicsModel {
 public:
  virtual ~DynamicsModel() = default;

  virtual std::string_view name() const = 0;
  virtual int stateDim() const = 0;
  virtual int controlDim() const = 0;
  // The position is the first positionDim() entries of the state (2 or 3).
  virtual int positionDim() const = 0;

  // xdot = f(x, u).
  virtual void evaluate(const ConstVectorRef& x, const ConstVectorRef& u,
                        VectorRef xdot) const = 0;
  // fx = df/dx (nx x nx), fu = df/du (nx x nu); every entry is written.
  virtual void jacobians(const ConstVectorRef& x, const ConstVectorRef& u,
                         MatrixRef fx, MatrixRef fu) const = 0;
};

}  // namespace pilqr
