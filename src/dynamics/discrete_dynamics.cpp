#include "pilqr/dynamics/discrete_dynamics.hpp"

namespace pilqr {

std::string_view integratorName(Integrator integrator) {
  return integrator == Integrator::kEuler ? "euler" : "rk4";
}

std::optional<Integrator> parseIntegrator(std::string_view name) {
  if (name == "euler") return Integrator::kEuler;
  if (name == "rk4") return Integrator::kRk4;
  return std::nullopt;
}

DiscreteDynamics::DiscreteDynamics(std::shared_ptr<const DynamicsModel> model, double dt,
                                   Integrator integrator)
    : model_(std::move(model)),
      dt_(dt),
      integrator_(integrator),
      nx_(model_->stateDim()),
      nu_(model_->controlDim()),
      stage_state_(nx_),
      fx_(nx_, nx_),
      fu_(nx_, nu_),
      tmp_x_(nx_, nx_) {
  for (int s = 0; s < 4; ++s) {
    k_[s].resize(nx_);
    kx_[s].resize(nx_, nx_);
    ku_[s].resize(nx_, nu_);
  }
}

void DiscreteDynamics::step(const ConstVectorRef& x, const ConstVectorRef& u, VectorRef x_next) {
  if (integrator_ == Integrator::kEuler) {
    model_->evaluate(x, u, k_[0]);
    x_next = x + dt_ * k_[0];
    return;
  }
  static constexpr double kStageFraction[4] = {0.0, 0.5, 0.5, 1.0};
  for (int s = 0; s < 4; ++s) {
    if (s == 0) {
      stage_state_ = x;
    } else {
      stage_state_ = x + (kStageFraction[s] * dt_) * k_[s - 1];
    }
    model_->evaluate(stage_state_, u, k_[s]);
  }
  x_next = x + (dt_ / 6.0) * (k_[0] + 2.0 * k_[1] + 2.0 * k_[2] + k_[3]);
}

void DiscreteDynamics::linearize(const ConstVectorRef& x, const ConstVectorRef& u, MatrixRef A,
                                 MatrixRef B) {
  if (integrator_ == Integrator::kEuler) {
    model_->jacobians(x, u, fx_, fu_);
    A = dt_ * fx_;
    A.diagonal().array() += 1.0;
    B = dt_ * fu_;
    return;
  }
  // Stage s evaluates f at x + c_s dt k_{s-1}, so
  //   dk_s/dx = fx (I + c_s dt dk_{s-1}/dx),  dk_s/du = fx c_s dt dk_{s-1}/du + fu.
  static constexpr double kStageFraction[4] = {0.0, 0.5, 0.5, 1.0};
  for (int s = 0; s < 4; ++s) {
    const double h = kStageFraction[s] * dt_;
    if (s == 0) {
      stage_state_ = x;
    } else {
      stage_state_ = x + h * k_[s - 1];
    }
    model_->evaluate(stage_state_, u, k_[s]);
    model_->jacobians(stage_state_, u, fx_, fu_);
    if (s == 0) {
      kx_[0] = fx_;
      ku_[0] = fu_;
    } else {
      tmp_x_ = h * kx_[s - 1];
      tmp_x_.diagonal().array() += 1.0;
      kx_[s].noalias() = fx_ * tmp_x_;
      ku_[s] = fu_;
      ku_[s].noalias() += h * (fx_ * ku_[s - 1]);
    }
  }
  A = (dt_ / 6.0) * (kx_[0] + 2.0 * kx_[1] + 2.0 * kx_[2] + kx_[3]);
  A.diagonal().array() += 1.0;
  B = (dt_ / 6.0) * (ku_[0] + 2.0 * ku_[1] + 2.0 * ku_[2] + ku_[3]);
}

}  // namespace pilqr
