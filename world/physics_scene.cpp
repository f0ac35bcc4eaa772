#include "world/physics_scene.hpp"

#include <btBulletDynamicsCommon.h>

namespace quadplan {
namespace {

btVector3 to_bt(const Eigen::Vector3d& v) {
  return btVector3(v.x(), v.y(), v.z());
}
Eigen::Vector3d from_bt(const btVector3& v) {
  return {v.x(), v.y(), v.z()};
}

// Collision groups whose masks are empty: Bullet's broad phase never pairs our bodies.
constexpr int kVehicleGroup = 1 << 6;
constexpr int kObstacleGroup = 1 << 7;

}  // namespace

struct PhysicsScene::Bodies {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};

  btSphereShape vehicle_shape{1.0};
  std::unique_ptr<btDefaultMotionState> vehicle_motion;
  std::unique_ptr<btRigidBody> vehicle;

  // One shape and object per obstacle; shapes are per object since radii differ.
  std::vector<std::unique_ptr<btSphereShape>> obstacle_shapes;
  std::vector<std::unique_ptr<btCollisionObject>> obstacle_objects;

  void clear() {
    for (auto& object : obstacle_objects) world.removeCollisionObject(object.get());
    obstacle_objects.clear();
    obstacle_shapes.clear();
    if (vehicle) world.removeRigidBody(vehicle.get());
    vehicle.reset();
    vehicle_motion.reset();
  }
  ~Bodies() { clear(); }
};

PhysicsScene::PhysicsScene(double physics_rate, double vehicle_radius, double vehicle_mass)
    : dt_(1.0 / physics_rate),
      vehicle_radius_(vehicle_radius),
      vehicle_mass_(vehicle_mass),
      bodies_(std::make_unique<Bodies>()) {
  bodies_->world.setGravity(btVector3(0, 0, 0));  // hover thrust cancels gravity
  // Only active objects (the vehicle) get their boxes recomputed each step.
  bodies_->world.setForceUpdateAllAabbs(false);
  bodies_->vehicle_shape.setUnscaledRadius(vehicle_radius_);
}

PhysicsScene::~PhysicsScene() = default;

void PhysicsScene::reset(const Eigen::Vector3d& start, const std::vector<Obstacle>& obstacles) {
  Bodies& b = *bodies_;
  b.clear();

  btTransform pose;
  pose.setIdentity();
  pose.setOrigin(to_bt(start));
  b.vehicle_motion = std::make_unique<btDefaultMotionState>(pose);
  btVector3 inertia(0, 0, 0);
  b.vehicle_shape.calculateLocalInertia(vehicle_mass_, inertia);
  btRigidBody::btRigidBodyConstructionInfo info(vehicle_mass_, b.vehicle_motion.get(),
                                                &b.vehicle_shape, inertia);
  info.m_linearDamping = 0;
  info.m_angularDamping = 0;
  b.vehicle = std::make_unique<btRigidBody>(info);
  b.vehicle->setActivationState(DISABLE_DEACTIVATION);
  b.vehicle->setSleepingThresholds(0, 0);
  b.world.addRigidBody(b.vehicle.get(), kVehicleGroup, 0);

  for (const Obstacle& o : obstacles) {
    pose.setOrigin(to_bt(o.center));
    auto shape = std::make_unique<btSphereShape>(o.radius);
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    object->setWorldTransform(pose);
    // Not simulated: never integrated, its box never recomputed by a step (see sync_obstacles).
    object->setActivationState(DISABLE_SIMULATION);
    b.world.addCollisionObject(object.get(), kObstacleGroup, 0);
    b.obstacle_shapes.push_back(std::move(shape));
    b.obstacle_objects.push_back(std::move(object));
  }
}

void PhysicsScene::sync_obstacles(const std::vector<Obstacle>& obstacles) {
  Bodies& b = *bodies_;
  btTransform pose;
  pose.setIdentity();
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    btCollisionObject& object = *b.obstacle_objects[i];
    if (to_bt(obstacles[i].center) == object.getWorldTransform().getOrigin()) continue;
    pose.setOrigin(to_bt(obstacles[i].center));
    object.setWorldTransform(pose);
    b.world.updateSingleAabb(&object);
  }
}

Eigen::Vector3d PhysicsScene::obstacle_position(std::size_t i) const {
  return from_bt(bodies_->obstacle_objects[i]->getWorldTransform().getOrigin());
}

void PhysicsScene::step(const Eigen::Vector3d& accel_command, const Eigen::Vector3d& friction) {
  Bodies& b = *bodies_;
  const Eigen::Vector3d v = from_bt(b.vehicle->getLinearVelocity());
  const Eigen::Vector3d force = vehicle_mass_ * (accel_command - friction.cwiseProduct(v));
  b.vehicle->applyCentralForce(to_bt(force));
  b.world.stepSimulation(dt_, 1, dt_);  // exactly one fixed step; forces are cleared after it
}

VehicleState PhysicsScene::vehicle() const {
  const btRigidBody& body = *bodies_->vehicle;
  return {from_bt(body.getCenterOfMassPosition()), from_bt(body.getLinearVelocity())};
}

}  // namespace quadplan
