#include "agents/quadrotor.hpp"

#include <cmath>

namespace quadplan {

const Eigen::Vector3d& action_direction(int action) {
  static const std::array<Eigen::Vector3d, kActionCount> directions = {
      Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),  Eigen::Vector3d(-1, 0, 0),
      Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 0, 1),
      Eigen::Vector3d(0, 0, -1)};
  return directions[action];
}

const char* action_name(int action) {
  static const char* names[kActionCount] = {"hover", "+x", "-x", "+y", "-y", "+z", "-z"};
  return names[action];
}

Eigen::Vector3d commanded_direction(const Eigen::Vector3d& a) {
  // The tolerance keeps a/|a| (whose norm may round to just above 1) as it is when given again.
  const double norm = a.norm();
  return norm <= 1 + 1e-9 ? a : Eigen::Vector3d(a / norm);
}

DiscreteModel DiscreteModel::exact(const Eigen::Vector3d& theta, double beta, double T) {
  DiscreteModel m;
  for (int a = 0; a < 3; ++a) {
    const double k = theta[a];
    const double x = k * T;
    // g1 = (1 - e^-kT) / k and g2 = (T - g1) / k; their series where kT is tiny, since the
    // closed forms cancel catastrophically there (and divide by zero at k = 0).
    double g1, g2;
    if (x < 1e-4) {
      g1 = T * (1 - x / 2 + x * x / 6);
      g2 = T * T * (0.5 - x / 6 + x * x / 24);
    } else {
      g1 = -std::expm1(-x) / k;
      g2 = (T - g1) / k;
    }
    m.vv[a] = std::exp(-x);
    m.pv[a] = g1;
    m.bv[a] = beta * g1;
    m.bp[a] = beta * g2;
  }
  return m;
}

Eigen::Matrix<double, 6, 6> DiscreteModel::A() const {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Identity();
  for (int a = 0; a < 3; ++a) {
    A(a, 3 + a) = pv[a];
    A(3 + a, 3 + a) = vv[a];
  }
  return A;
}

Eigen::Matrix<double, 6, 3> DiscreteModel::B() const {
  Eigen::Matrix<double, 6, 3> B = Eigen::Matrix<double, 6, 3>::Zero();
  for (int a = 0; a < 3; ++a) {
    B(a, a) = bp[a];
    B(3 + a, a) = bv[a];
  }
  return B;
}

}  // namespace quadplan
