#include "planners/friction_estimator.hpp"

#include <gtest/gtest.h>

#include "agents/environment.hpp"

namespace quadplan {
namespace {

// Records a flown trajectory in the Bullet world with a known friction and estimates it back.
TEST(FrictionEstimator, ConvergesOnARecordedTrajectory) {
  Scenario s;
  s.vehicle.start = {0, 0, 5};
  s.vehicle.goal = Eigen::Vector3d(9, 9, 9);
  s.vehicle.friction = {0.15, 0.3, 0.45};
  Environment env(s);
  env.reset(1);
  FrictionEstimator estimator;
  const int actions[] = {kPlusX, kPlusY, kPlusZ, kMinusX, kMinusY, kMinusZ, kPlusX, kPlusY};
  Eigen::Vector3d previous_width = Eigen::Vector3d::Constant(1e9);
  for (int k = 0; k < 24; ++k) {
    const int a = actions[k % 8];
    const VehicleState before = env.observation().vehicle;
    env.step(a);
    const VehicleState after = env.observation().vehicle;
    estimator.add(before.position, before.velocity, action_direction(a), s.vehicle.beta,
                  env.decision_period(), after.position, after.velocity);
    if (k >= 8) {
      // The box shrinks as data comes in and keeps the true value.
      const Eigen::Vector3d width = estimator.half_width();
      EXPECT_TRUE((width.array() <= previous_width.array() * 1.05).all()) << k;
      previous_width = width;
      const Eigen::Vector3d error = (estimator.estimate() - s.vehicle.friction).cwiseAbs();
      EXPECT_TRUE((error.array() <= width.array()).all())
          << "step " << k << " error " << error.transpose() << " width " << width.transpose();
    }
  }
  EXPECT_EQ(estimator.transitions(), 24);
  EXPECT_LT((estimator.estimate() - s.vehicle.friction).cwiseAbs().maxCoeff(), 0.01);
  EXPECT_LT(estimator.half_width().maxCoeff(), 0.2);  // half the usual prior box [0.1, 0.5]
}

TEST(FrictionEstimator, WithoutDataTheBoxIsHuge) {
  FrictionEstimator estimator;
  EXPECT_GT(estimator.half_width().minCoeff(), 1.0);
  EXPECT_EQ(estimator.estimate(), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace quadplan
