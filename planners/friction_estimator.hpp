// Friction theta from observed transitions, by regularised least squares with a confidence
// ellipsoid (Abbasi-Yadkori et al. 2011), as in Leurent et al. 2020's robust-adaptive planner.
//
// Integrating v' = beta u - theta v over one decision period gives, exactly and per axis,
//   v+ - v - beta u T = -theta (p+ - p),
// a regression linear in theta whose features are the displacements: no derivative estimate
// needed. The features are diagonal, so the Gram matrix is too.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace quadplan {

struct FrictionEstimatorParams {
  double lambda = 1e-6;          // ridge regularisation (rl-agents' default)
  double delta = 0.9;            // confidence level parameter of the ellipsoid
  double parameter_bound = 1.0;  // S: a bound on |theta|, 1/s
  // sigma of the regression's noise, m/s. Bullet's semi-implicit Euler at dt differs from the
  // exact integral by theta dt |v+ - v|: up to ~2e-3 m/s at theta 0.5, dt 0.01 s and a 0.4 m/s
  // change per decision, so 2e-3: an integrator bias, not noise, so not a strict guarantee.
  double noise_std = 2e-3;
};

class FrictionEstimator {
 public:
  explicit FrictionEstimator(const FrictionEstimatorParams& params = {}) : params_(params) {
    reset();
  }

  void reset();
  // One transition over `period_s` with the unit command `u` and acceleration gain `beta`.
  void add(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& u,
           double beta, double period_s, const Eigen::Vector3d& p_next,
           const Eigen::Vector3d& v_next);

  Eigen::Vector3d estimate() const;  // ridge estimate, 1/s
  // The box around the estimate that contains the confidence ellipsoid, 1/s per axis.
  Eigen::Vector3d half_width() const;
  int transitions() const { return transitions_; }

 private:
  FrictionEstimatorParams params_;
  Eigen::Array3d gram_;    // diagonal of G = Phi^T Phi + lambda I
  Eigen::Array3d moment_;  // Phi^T y
  int transitions_ = 0;
};

}  // namespace quadplan
