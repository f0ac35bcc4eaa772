// The quadrotor's point-mass model of the seed: x = [p, v], x' = A(theta) x + B(beta) u with
// per-axis friction theta, discretised exactly over a decision period.
#pragma once

#include <Eigen/Core>
#include <array>

namespace quadplan {

// The discrete actions: hover, then a unit command along +x, -x, +y, -y, +z, -z.
constexpr int kActionCount = 7;
enum Action : int { kHover = 0, kPlusX, kMinusX, kPlusY, kMinusY, kPlusZ, kMinusZ };

// Unit command direction of an action (zero for hover).
const Eigen::Vector3d& action_direction(int action);
const char* action_name(int action);
// The direction a continuous command flies: `a` itself when |a| <= 1 (within rounding), else a
// scaled to |a| = 1. Idempotent, so a recorded direction replays exactly. `a` must be finite.
Eigen::Vector3d commanded_direction(const Eigen::Vector3d& a);

// Exact zero-order-hold discretisation of p' = v, v' = -theta v + beta u, per axis:
//   p+ = p + pv v + bp u,   v+ = vv v + bv u   (u the unit command direction).
struct DiscreteModel {
  Eigen::Array3d pv = Eigen::Array3d::Zero();
  Eigen::Array3d vv = Eigen::Array3d::Ones();
  Eigen::Array3d bp = Eigen::Array3d::Zero();
  Eigen::Array3d bv = Eigen::Array3d::Zero();

  // Closed form of the matrix exponential; friction may be 0 on an axis.
  static DiscreteModel exact(const Eigen::Vector3d& theta, double beta, double period_s);

  void step(Eigen::Vector3d& p, Eigen::Vector3d& v, const Eigen::Vector3d& u) const {
    p.array() += pv * v.array() + bp * u.array();
    v.array() = vv * v.array() + bv * u.array();
  }

  // The same transition as 6x6 and 6x3 matrices on x = [p, v].
  Eigen::Matrix<double, 6, 6> A() const;
  Eigen::Matrix<double, 6, 3> B() const;
};

}  // namespace quadplan
