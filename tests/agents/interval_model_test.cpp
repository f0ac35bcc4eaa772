#include "agents/interval_model.hpp"

#include <gtest/gtest.h>

#include "world/random.hpp"

namespace quadplan {
namespace {

PlanningContext open_context() {
  PlanningContext c;
  c.period = 0.2;
  c.beta = 1.0;
  c.goal = {50, 0, 0};
  c.inner_bounds.min = Eigen::Vector3d::Constant(-100);
  c.inner_bounds.max = Eigen::Vector3d::Constant(100);
  return c;
}

// For theta sampled in the box, the exact trajectory stays inside the predicted interval.
TEST(IntervalModel, ContainsTrajectoriesForSampledFriction) {
  const PlanningContext base = open_context();
  IntervalContext ctx;
  ctx.base = &base;
  const Eigen::Vector3d lo(0.1, 0.2, 0.05), hi(0.5, 0.3, 0.4);
  ctx.set_theta_box(lo, hi);
  const Eigen::Vector3d p0(1, -2, 3), v0(0.5, -1.0, 0.2);
  Rng rng(9);
  const int plan[] = {kPlusX, kPlusX,  kMinusY, kHover, kPlusZ, kMinusX,
                      kPlusY, kMinusZ, kPlusX,  kHover, kPlusX, kPlusY};
  for (int sample = 0; sample < 200; ++sample) {
    Eigen::Vector3d theta;
    for (int a = 0; a < 3; ++a) theta[a] = rng.uniform(lo[a], hi[a]);
    if (sample == 0) theta = lo;
    if (sample == 1) theta = hi;
    const DiscreteModel truth = DiscreteModel::exact(theta, base.beta, base.period);
    IntervalModel box(&ctx, p0, v0);
    Eigen::Vector3d p = p0, v = v0;
    for (int action : plan) {
      box.step(action);
      truth.step(p, v, action_direction(action));
      const double eps = 1e-9;
      ASSERT_TRUE((p.array() >= box.position_min().array() - eps).all() &&
                  (p.array() <= box.position_max().array() + eps).all())
          << "theta " << theta.transpose() << " p " << p.transpose();
      ASSERT_TRUE((v.array() >= box.velocity_min().array() - eps).all() &&
                  (v.array() <= box.velocity_max().array() + eps).all());
    }
  }
}

TEST(IntervalModel, PointBoxMatchesPlanningModel) {
  PlanningContext base = open_context();
  base.friction = {0.3, 0.3, 0.3};
  base.model = DiscreteModel::exact(base.friction, base.beta, base.period);
  IntervalContext ctx;
  ctx.base = &base;
  ctx.set_theta_box(base.friction, base.friction);
  IntervalModel box(&ctx, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0));
  PlanningModel point(&base, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0));
  for (int a : {kPlusX, kPlusY, kMinusZ}) EXPECT_NEAR(box.step(a), point.step(a), 1e-12);
  EXPECT_TRUE(box.position_min().isApprox(point.position(), 1e-12));
  EXPECT_TRUE(box.position_max().isApprox(point.position(), 1e-12));
}

TEST(IntervalModel, PessimisticAboutObstacles) {
  PlanningContext base = open_context();
  base.vehicle_radius = 0.3;
  // A sphere whose reach ends 0.5 m beyond the nominal path's end but inside the wide box.
  base.cx = {2.0f};
  base.cy = {1.5f};
  base.cz = {0.0f};
  base.vx = base.vy = base.vz = {0.0f};
  base.reach = {1.0f};
  IntervalContext ctx;
  ctx.base = &base;
  ctx.set_theta_box(Eigen::Vector3d::Constant(0.0), Eigen::Vector3d::Constant(2.0));
  IntervalModel box(&ctx, Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 2, 0));
  box.step(kHover);
  EXPECT_EQ(box.step(kHover), 0.0);  // some theta in the box brings it within the margin
}

}  // namespace
}  // namespace quadplan
