#include "planners/friction_estimator.hpp"

#include <cmath>

namespace quadplan {

void FrictionEstimator::reset() {
  gram_ = Eigen::Array3d::Constant(params_.lambda);
  moment_.setZero();
  transitions_ = 0;
}

void FrictionEstimator::add(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                            const Eigen::Vector3d& u, double beta, double period_s,
                            const Eigen::Vector3d& p_next, const Eigen::Vector3d& v_next) {
  const Eigen::Array3d phi = -(p_next - p).array();
  const Eigen::Array3d y = (v_next - v - beta * period_s * u).array();
  gram_ += phi * phi;
  moment_ += phi * y;
  ++transitions_;
}

Eigen::Vector3d FrictionEstimator::estimate() const {
  return (moment_ / gram_).matrix();
}

Eigen::Vector3d FrictionEstimator::half_width() const {
  // beta_N = sigma sqrt(2 log(sqrt(det G / lambda^d) / delta)) + sqrt(lambda d) S, and the
  // ellipsoid ||theta - hat||_G <= beta_N spans beta_N sqrt((G^-1)_ii) on axis i.
  const double d = 3.0;
  const double log_det_ratio = (gram_ / params_.lambda).log().sum();
  const double radius =
      params_.noise_std * std::sqrt(2.0 * (0.5 * log_det_ratio - std::log(params_.delta))) +
      std::sqrt(params_.lambda * d) * params_.parameter_bound;
  return (radius / gram_.sqrt()).matrix();
}

}  // namespace quadplan
