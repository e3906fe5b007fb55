// SPDX-License-Identifier: BSD-3-Clause
// Dynamics models and their discretization.
//
// Every registered model is checked under both integrators against quantities
// computed independently here: finite differences of the maps (Jacobians), a
// hand-written Euler / classic RK4 step built only from evaluate(), and a few
// closed-form motions written from the model equations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>

#include "pilqr/dynamics/discrete_dynamics.hpp"
#include "pilqr/dynamics/registry.hpp"
#include "test_support.hpp"

namespace {

using pilqr::DiscreteDynamics;
using pilqr::DynamicsModel;
using pilqr::Integrator;
using pilqr::Matrix;
using pilqr::Vector;

constexpr double kDt = 0.1;
using pilqr::test::kNaN;
using pilqr::test::nearMatrix;

// |a - b| <= tol * (1 + max|entry|), entry by entry: absolute near zero, relative for large entries.
// Random state / control for a model. The quadrotor pitch stays within +-1 rad
// (its Euler-angle kinematics are singular at +-pi/2).
struct Sample {
  Vector x, u;
};

Sample randomSample(const DynamicsModel& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> state(-1.5, 1.5), control(-1.0, 1.0), pitch(-1.0, 1.0);
  Sample s{Vector(model.stateDim()), Vector(model.controlDim())};
  for (int i = 0; i < s.x.size(); ++i) s.x(i) = state(rng);
  for (int i = 0; i < s.u.size(); ++i) s.u(i) = control(rng);
  if (model.name() == "quadrotor6d") s.x(4) = pitch(rng);
  return s;
}

Vector f(const DynamicsModel& model, const Vector& x, const Vector& u) {
  Vector xdot(model.stateDim());
  model.evaluate(x, u, xdot);
  return xdot;
}

// Central differences of a vector function g(z) around z: column c is dg/dz_c.
template <class G>
Matrix centralDifference(G&& g, const Vector& z, int rows) {
  Matrix J(rows, z.size());
  for (int c = 0; c < z.size(); ++c) {
    const double h = 1e-6 * std::max(1.0, std::abs(z(c)));
    Vector zp = z, zm = z;
    zp(c) += h;
    zm(c) -= h;
    J.col(c) = (g(zp) - g(zm)) / (2.0 * h);
  }
  return J;
}

// Independent reference integrators, from evaluate() only.
Vector eulerStep(const DynamicsModel& model, const Vector& x, const Vector& u, double dt) {
  return x + dt * f(model, x, u);
}

Vector rk4Step(const DynamicsModel& model, const Vector& x, const Vector& u, double dt) {
  const Vector k1 = f(model, x, u);
  const Vector k2 = f(model, x + 0.5 * dt * k1, u);
  const Vector k3 = f(model, x + 0.5 * dt * k2, u);
  const Vector k4 = f(model, x + dt * k3, u);
  return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

Vector step(DiscreteDynamics& d, const Vector& x, const Vector& u) {
  Vector next(d.stateDim());
  d.step(x, u, next);
  return next;
}

// Rolls a model forward K steps under a constant control.
Vector simulate(const std::shared_ptr<const DynamicsModel>& model, Integrator integrator, Vector x,
                const Vector& u, int K, double dt = kDt) {
  DiscreteDynamics d(model, dt, integrator);
  for (int k = 0; k < K; ++k) x = step(d, x, u);
  return x;
}

// ---------------------------------------------------------------------------
// Parameterized over every registered model x both integrators.

using ModelCase = std::tuple<std::string, Integrator>;

class EveryModel : public ::testing::TestWithParam<ModelCase> {
 protected:
  void SetUp() override {
    model_ = pilqr::makeDynamics(std::get<0>(GetParam()));
    integrator_ = std::get<1>(GetParam());
    // Seed per case so failures are reproducible and the cases see different points.
    rng_.seed(1234u + static_cast<unsigned>(std::hash<std::string>{}(std::get<0>(GetParam())) % 1000) +
              (integrator_ == Integrator::kRk4 ? 7u : 0u));
  }

  static constexpr int kSamples = 6;
  std::shared_ptr<const DynamicsModel> model_;
  Integrator integrator_ = Integrator::kEuler;
  std::mt19937 rng_;
};

TEST_P(EveryModel, ModelMetadataIsConsistent) {
  EXPECT_EQ(std::string(model_->name()), std::get<0>(GetParam()));
  EXPECT_GT(model_->stateDim(), 0);
  EXPECT_GT(model_->controlDim(), 0);
  EXPECT_TRUE(model_->positionDim() == 2 || model_->positionDim() == 3);
  EXPECT_LE(model_->positionDim(), model_->stateDim());
}

// (a) The discrete Jacobians are the derivatives of the discrete map.
TEST_P(EveryModel, DiscreteLinearizationMatchesFiniteDifferencesOfStep) {
  DiscreteDynamics d(model_, kDt, integrator_);
  const int nx = d.stateDim(), nu = d.controlDim();
  for (int sample = 0; sample < kSamples; ++sample) {
    SCOPED_TRACE("sample " + std::to_string(sample));
    const Sample s = randomSample(*model_, rng_);
    // Prefilled with NaN: linearize must write every entry.
    Matrix A = Matrix::Constant(nx, nx, kNaN), B = Matrix::Constant(nx, nu, kNaN);
    d.linearize(s.x, s.u, A, B);

    DiscreteDynamics reference(model_, kDt, integrator_);  // separate scratch
    const Matrix A_fd =
        centralDifference([&](const Vector& x) { return step(reference, x, s.u); }, s.x, nx);
    const Matrix B_fd =
        centralDifference([&](const Vector& u) { return step(reference, s.x, u); }, s.u, nx);
    EXPECT_TRUE(nearMatrix(A, A_fd, 1e-6));
    EXPECT_TRUE(nearMatrix(B, B_fd, 1e-6));
  }
}

// linearize() runs the stages itself; it must leave step() unaffected (shared scratch).
TEST_P(EveryModel, LinearizeDoesNotDisturbStep) {
  DiscreteDynamics d(model_, kDt, integrator_);
  const Sample s = randomSample(*model_, rng_), other = randomSample(*model_, rng_);
  const Vector before = step(d, s.x, s.u);
  Matrix A(d.stateDim(), d.stateDim()), B(d.stateDim(), d.controlDim());
  d.linearize(other.x, other.u, A, B);
  EXPECT_TRUE(nearMatrix(step(d, s.x, s.u), before, 1e-15));
}

// (b) The continuous Jacobians are the derivatives of f.
TEST_P(EveryModel, ContinuousJacobiansMatchFiniteDifferencesOfEvaluate) {
  const int nx = model_->stateDim(), nu = model_->controlDim();
  for (int sample = 0; sample < kSamples; ++sample) {
    SCOPED_TRACE("sample " + std::to_string(sample));
    const Sample s = randomSample(*model_, rng_);
    Matrix fx = Matrix::Constant(nx, nx, kNaN), fu = Matrix::Constant(nx, nu, kNaN);
    model_->jacobians(s.x, s.u, fx, fu);
    const Matrix fx_fd =
        centralDifference([&](const Vector& x) { return f(*model_, x, s.u); }, s.x, nx);
    const Matrix fu_fd =
        centralDifference([&](const Vector& u) { return f(*model_, s.x, u); }, s.u, nx);
    EXPECT_TRUE(nearMatrix(fx, fx_fd, 1e-6));
    EXPECT_TRUE(nearMatrix(fu, fu_fd, 1e-6));
  }
}

// (c) step() is the integrator it claims to be.
TEST_P(EveryModel, StepMatchesIndependentIntegrator) {
  for (const double dt : {kDt, 0.37}) {
    DiscreteDynamics d(model_, dt, integrator_);
    for (int sample = 0; sample < kSamples; ++sample) {
      SCOPED_TRACE("dt " + std::to_string(dt) + " sample " + std::to_string(sample));
      const Sample s = randomSample(*model_, rng_);
      const Vector expected = integrator_ == Integrator::kEuler ? eulerStep(*model_, s.x, s.u, dt)
                                                                : rk4Step(*model_, s.x, s.u, dt);
      EXPECT_TRUE(nearMatrix(step(d, s.x, s.u), expected, 1e-13));
    }
  }
}

std::string caseName(const ::testing::TestParamInfo<ModelCase>& info) {
  return std::get<0>(info.param) + "_" + std::string(pilqr::integratorName(std::get<1>(info.param)));
}

INSTANTIATE_TEST_SUITE_P(AllModels, EveryModel,
                         ::testing::Combine(::testing::ValuesIn(pilqr::dynamicsNames()),
                                            ::testing::Values(Integrator::kEuler, Integrator::kRk4)),
                         caseName);

// The registry must at least hold the four models the library documents; the
// parameterized suite above would silently shrink if one disappeared.
TEST(Registry, ListsTheDocumentedModels) {
  const auto names = pilqr::dynamicsNames();
  for (const char* expected : {"unicycle", "bicycle", "double_integrator", "quadrotor6d"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
}

// ---------------------------------------------------------------------------
// (d) Physical sanity checks, written from the model equations.

class BothIntegrators : public ::testing::TestWithParam<Integrator> {};

// Zero controls keep heading and speed; the position moves v dt K along the heading
// (exact for both integrators: the velocity is constant along the solution).
TEST_P(BothIntegrators, UnicycleCoastsStraightAtConstantSpeed) {
  const auto model = pilqr::makeDynamics("unicycle");
  const double theta = 0.7, v = 2.0;
  const int K = 30;
  Vector x0(4);
  x0 << 1.0, -2.0, theta, v;
  const Vector x = simulate(model, GetParam(), x0, Vector::Zero(2), K);
  Vector expected(4);
  expected << 1.0 + v * kDt * K * std::cos(theta), -2.0 + v * kDt * K * std::sin(theta), theta, v;
  EXPECT_TRUE(nearMatrix(x, expected, 1e-12));
}

// Constant turn rate omega and speed v: a circle of radius v/omega, so after
// one period 2 pi / omega the unicycle is back where it started (RK4 only:
// Euler drifts outward by O(dt)).
TEST(UnicycleCircle, ReturnsToStartAfterOnePeriodWithRk4) {
  const auto model = pilqr::makeDynamics("unicycle");
  const double omega = 2.0 * std::numbers::pi / 5.0, v = 1.5;  // period 5 s = 50 steps of 0.1
  Vector x0(4), u(2);
  x0 << 3.0, 4.0, 0.2, v;
  u << omega, 0.0;
  const Vector x = simulate(model, Integrator::kRk4, x0, u, 50);
  EXPECT_NEAR(x(0), x0(0), 1e-6);
  EXPECT_NEAR(x(1), x0(1), 1e-6);
  EXPECT_NEAR(x(2), x0(2) + 2.0 * std::numbers::pi, 1e-12);  // headings are not wrapped
  EXPECT_NEAR(x(3), v, 1e-12);
  // Half a period later it is on the opposite side, one diameter away.
  const Vector half = simulate(model, Integrator::kRk4, x0, u, 25);
  EXPECT_NEAR((half.head<2>() - x0.head<2>()).norm(), 2.0 * v / omega, 1e-6);
}

// Acceleration input a: speed grows by a t; with zero heading the distance is v0 t + a t^2 / 2
// (exact for RK4, which integrates this polynomial exactly).
TEST(UnicycleAcceleration, Rk4IsExactForConstantAcceleration) {
  const auto model = pilqr::makeDynamics("unicycle");
  Vector x0(4), u(2);
  x0 << 0.0, 0.0, 0.0, 1.0;
  u << 0.0, 0.5;
  const int K = 20;
  const double t = K * kDt;
  const Vector x = simulate(model, Integrator::kRk4, x0, u, K);
  EXPECT_NEAR(x(0), 1.0 * t + 0.5 * 0.5 * t * t, 1e-12);
  EXPECT_NEAR(x(1), 0.0, 1e-12);
  EXPECT_NEAR(x(3), 1.0 + 0.5 * t, 1e-12);
}

// Zero roll/pitch/yaw and body velocity (1, 0, 0): flies along +x at 1 m/s.
TEST_P(BothIntegrators, QuadrotorLevelFlightAlongBodyX) {
  const auto model = pilqr::makeDynamics("quadrotor6d");
  Vector x0 = Vector::Zero(6), u = Vector::Zero(6);
  x0.head<3>() << 1.0, 2.0, 3.0;
  u(0) = 1.0;
  const int K = 25;
  const Vector x = simulate(model, GetParam(), x0, u, K);
  Vector expected = x0;
  expected(0) += 1.0 * kDt * K;
  EXPECT_TRUE(nearMatrix(x, expected, 1e-12));
}

// Yaw psi = pi/2 turns body x into world +y; body z stays world z at zero roll/pitch.
TEST(QuadrotorKinematics, YawRotatesBodyVelocityIntoWorldFrame) {
  const auto model = pilqr::makeDynamics("quadrotor6d");
  Vector x = Vector::Zero(6), u = Vector::Zero(6);
  x(5) = std::numbers::pi / 2.0;
  u << 1.0, 0.0, 0.5, 0.0, 0.0, 0.0;
  const Vector xdot = f(*model, x, u);
  Vector expected = Vector::Zero(6);
  expected << 0.0, 1.0, 0.5, 0.0, 0.0, 0.0;
  EXPECT_TRUE(nearMatrix(xdot, expected, 1e-15));
}

// At zero roll and pitch the body rates are the Euler-angle rates, and a pure
// pitch theta tilts body x out of the horizontal plane: R_y(theta) (1,0,0) = (cos theta, 0, -sin theta).
TEST(QuadrotorKinematics, BodyRatesAtLevelAndPitchedBodyVelocity) {
  const auto model = pilqr::makeDynamics("quadrotor6d");
  Vector x = Vector::Zero(6), u(6);
  u << 0.0, 0.0, 0.0, 0.3, -0.2, 0.7;
  Vector xdot = f(*model, x, u);
  EXPECT_TRUE(nearMatrix(xdot.tail<3>(), u.tail<3>(), 1e-15));

  const double theta = 0.4;
  x(4) = theta;
  u.setZero();
  u(0) = 2.0;
  xdot = f(*model, x, u);
  Vector expected = Vector::Zero(6);
  expected.head<3>() << 2.0 * std::cos(theta), 0.0, -2.0 * std::sin(theta);
  EXPECT_TRUE(nearMatrix(xdot, expected, 1e-15));
}

// Yaw rate v tan(delta) / L uses the wheelbase parameter; the default matches
// dynamicsParameterDefaults().
TEST(BicycleKinematics, YawRateUsesWheelbase) {
  const double v = 3.0, delta = 0.3;
  Vector x(4), u(2);
  x << 0.5, -0.5, 0.2, v;
  u << delta, 0.8;
  for (const double L : {1.2, 2.5, 4.0}) {
    const auto model = pilqr::makeDynamics("bicycle", {{"wheelbase", L}});
    const Vector xdot = f(*model, x, u);
    EXPECT_NEAR(xdot(2), v * std::tan(delta) / L, 1e-14) << "L = " << L;
    EXPECT_NEAR(xdot(0), v * std::cos(0.2), 1e-14);
    EXPECT_NEAR(xdot(1), v * std::sin(0.2), 1e-14);
    EXPECT_NEAR(xdot(3), 0.8, 1e-14);
  }
  const double L_default = pilqr::dynamicsParameterDefaults("bicycle").at("wheelbase");
  EXPECT_GT(L_default, 0.0);
  const Vector xdot = f(*pilqr::makeDynamics("bicycle"), x, u);
  EXPECT_NEAR(xdot(2), v * std::tan(delta) / L_default, 1e-14);
}

// Constant steering and speed: a circle of radius L / tan(delta).
TEST(BicycleKinematics, ConstantSteeringDrivesTheTurningCircle) {
  const double L = 2.0, delta = 0.25, v = 2.0;
  const auto model = pilqr::makeDynamics("bicycle", {{"wheelbase", L}});
  const double radius = L / std::tan(delta), omega = v / radius;
  const int K = 40;
  const double t = K * kDt;
  Vector x0(4), u(2);
  x0 << 0.0, 0.0, 0.0, v;
  u << delta, 0.0;
  const Vector x = simulate(model, Integrator::kRk4, x0, u, K);
  // Heading 0 at the origin, turning left: centre at (0, radius).
  EXPECT_NEAR(x(0), radius * std::sin(omega * t), 1e-6);
  EXPECT_NEAR(x(1), radius * (1.0 - std::cos(omega * t)), 1e-6);
  EXPECT_NEAR(x(2), omega * t, 1e-12);
}

// Euler on the double integrator: p + dt v, v + dt a. RK4 is exact on it:
// p + t v + t^2 a / 2 after any number of steps.
TEST(DoubleIntegratorKinematics, EulerAndExactRk4) {
  const auto model = pilqr::makeDynamics("double_integrator");
  Vector x0(4), u(2);
  x0 << 1.0, 2.0, -0.5, 0.25;
  u << 0.3, -0.7;
  Vector euler(4);
  euler << 1.0 + kDt * -0.5, 2.0 + kDt * 0.25, -0.5 + kDt * 0.3, 0.25 - kDt * 0.7;
  EXPECT_TRUE(nearMatrix(simulate(model, Integrator::kEuler, x0, u, 1), euler, 1e-15));

  const int K = 17;
  const double t = K * kDt;
  Vector exact(4);
  exact << 1.0 - 0.5 * t + 0.5 * 0.3 * t * t, 2.0 + 0.25 * t - 0.5 * 0.7 * t * t, -0.5 + 0.3 * t,
      0.25 - 0.7 * t;
  EXPECT_TRUE(nearMatrix(simulate(model, Integrator::kRk4, x0, u, K), exact, 1e-12));
}

INSTANTIATE_TEST_SUITE_P(Integrators, BothIntegrators,
                         ::testing::Values(Integrator::kEuler, Integrator::kRk4),
                         [](const ::testing::TestParamInfo<Integrator>& info) {
                           return std::string(pilqr::integratorName(info.param));
                         });

// ---------------------------------------------------------------------------
// Registry errors and integrator names.

TEST(Registry, RejectsUnknownModel) {
  EXPECT_THROW(pilqr::makeDynamics("hovercraft"), std::invalid_argument);
  EXPECT_THROW(pilqr::makeDynamics(""), std::invalid_argument);
  EXPECT_THROW(pilqr::dynamicsParameterDefaults("hovercraft"), std::invalid_argument);
  try {
    pilqr::makeDynamics("hovercraft");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hovercraft"), std::string::npos) << e.what();
  }
}

TEST(Registry, RejectsUnknownParameters) {
  EXPECT_THROW(pilqr::makeDynamics("unicycle", {{"wheelbase", 2.0}}), std::invalid_argument);
  EXPECT_THROW(pilqr::makeDynamics("bicycle", {{"length", 2.0}}), std::invalid_argument);
  EXPECT_THROW(pilqr::makeDynamics("quadrotor6d", {{"mass", 0.03}}), std::invalid_argument);
  try {
    pilqr::makeDynamics("bicycle", {{"length", 2.0}});
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("length"), std::string::npos) << e.what();
  }
}

TEST(Registry, RejectsNonPositiveOrNonFiniteParameters) {
  EXPECT_THROW(pilqr::makeDynamics("bicycle", {{"wheelbase", 0.0}}), std::invalid_argument);
  EXPECT_THROW(pilqr::makeDynamics("bicycle", {{"wheelbase", -1.0}}), std::invalid_argument);
  EXPECT_THROW(pilqr::makeDynamics("bicycle", {{"wheelbase", kNaN}}), std::invalid_argument);
  EXPECT_NO_THROW(pilqr::makeDynamics("bicycle", {{"wheelbase", 3.0}}));
}

TEST(Integrators, NamesRoundTrip) {
  for (const Integrator i : {Integrator::kEuler, Integrator::kRk4})
    EXPECT_EQ(pilqr::parseIntegrator(pilqr::integratorName(i)), i);
  EXPECT_FALSE(pilqr::parseIntegrator("midpoint").has_value());
}

}  // namespace
