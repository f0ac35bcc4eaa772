#include "agents/quadrotor.hpp"

#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

namespace quadplan {
namespace {

// The continuous system augmented with the input: d/dt [x; u] = [[Ac, Bc], [0, 0]] [x; u], so
// exp(M T) holds the exact discrete A and B.
std::pair<Eigen::Matrix<double, 6, 6>, Eigen::Matrix<double, 6, 3>> expm_discretisation(
    const Eigen::Vector3d& theta, double beta, double T) {
  Eigen::Matrix<double, 9, 9> M = Eigen::Matrix<double, 9, 9>::Zero();
  for (int a = 0; a < 3; ++a) {
    M(a, 3 + a) = 1.0;
    M(3 + a, 3 + a) = -theta[a];
    M(3 + a, 6 + a) = beta;
  }
  const Eigen::Matrix<double, 9, 9> E = (M * T).exp();
  return {E.block<6, 6>(0, 0), E.block<6, 3>(0, 6)};
}

TEST(DiscreteModel, MatchesMatrixExponential) {
  for (const Eigen::Vector3d& theta :
       {Eigen::Vector3d(0.3, 0.3, 0.3), Eigen::Vector3d(0.1, 0.5, 2.0),
        Eigen::Vector3d(0.0, 1e-7, 5.0)}) {
    for (double T : {0.01, 0.2, 1.0}) {
      const DiscreteModel m = DiscreteModel::exact(theta, 0.8, T);
      const auto [A, B] = expm_discretisation(theta, 0.8, T);
      EXPECT_TRUE(m.A().isApprox(A, 1e-10)) << "theta " << theta.transpose() << " T " << T;
      EXPECT_TRUE(m.B().isApprox(B, 1e-10)) << "theta " << theta.transpose() << " T " << T;
    }
  }
}

TEST(DiscreteModel, StepEqualsMatrixForm) {
  const DiscreteModel m = DiscreteModel::exact({0.3, 0.4, 0.5}, 1.0, 0.2);
  Eigen::Vector3d p(1, 2, 3), v(0.5, -0.5, 0.1);
  Eigen::Matrix<double, 6, 1> x;
  x << p, v;
  const Eigen::Vector3d u = action_direction(kMinusY);
  const Eigen::Matrix<double, 6, 1> expected = m.A() * x + m.B() * u;
  m.step(p, v, u);
  EXPECT_TRUE(p.isApprox(expected.head<3>(), 1e-12));
  EXPECT_TRUE(v.isApprox(expected.tail<3>(), 1e-12));
}

TEST(DiscreteModel, TwoHalfStepsEqualOneStep) {
  const Eigen::Vector3d theta(0.3, 0.6, 0.9);
  const DiscreteModel whole = DiscreteModel::exact(theta, 1.0, 0.4);
  const DiscreteModel half = DiscreteModel::exact(theta, 1.0, 0.2);
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero(), v1(1, 0, -1), p2 = p1, v2 = v1;
  const Eigen::Vector3d u(1, 1, 0);
  whole.step(p1, v1, u);
  half.step(p2, v2, u);
  half.step(p2, v2, u);
  EXPECT_TRUE(p1.isApprox(p2, 1e-12));
  EXPECT_TRUE(v1.isApprox(v2, 1e-12));
}

TEST(Actions, SevenUnitDirections) {
  EXPECT_EQ(action_direction(kHover).norm(), 0.0);
  for (int a = 1; a < kActionCount; ++a) EXPECT_EQ(action_direction(a).norm(), 1.0);
  EXPECT_EQ(action_direction(kPlusZ), Eigen::Vector3d(0, 0, 1));
  EXPECT_STREQ(action_name(kMinusX), "-x");
}

}  // namespace
}  // namespace quadplan
