#include "world/collision_scene.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <limits>

namespace quadplan {

struct CollisionScene::Objects {
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::unique_ptr<fcl::CollisionObjectd> vehicle;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  std::vector<bool> moving;
};

CollisionScene::CollisionScene() : objects_(std::make_unique<Objects>()) {}
CollisionScene::~CollisionScene() = default;

void CollisionScene::reset(double vehicle_radius, const Eigen::Vector3d& vehicle,
                           const std::vector<Obstacle>& obstacles) {
  Objects& s = *objects_;
  s.manager.clear();
  s.obstacles.clear();
  s.moving.clear();
  s.vehicle =
      std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(vehicle_radius));
  s.vehicle->setTranslation(vehicle);
  s.vehicle->computeAABB();
  std::vector<fcl::CollisionObjectd*> raw;
  for (const Obstacle& o : obstacles) {
    auto object = std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(o.radius));
    object->setTranslation(o.center);
    object->computeAABB();
    raw.push_back(object.get());
    s.moving.push_back(o.moves());
    s.obstacles.push_back(std::move(object));
  }
  s.manager.registerObjects(raw);
  s.manager.setup();
}

void CollisionScene::update(const Eigen::Vector3d& vehicle,
                            const std::vector<Obstacle>& obstacles) {
  Objects& s = *objects_;
  s.vehicle->setTranslation(vehicle);
  s.vehicle->computeAABB();
  bool any_moved = false;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (!s.moving[i]) continue;
    s.obstacles[i]->setTranslation(obstacles[i].center);
    s.obstacles[i]->computeAABB();
    any_moved = true;
  }
  if (any_moved) s.manager.update();
}

bool CollisionScene::vehicle_collides() const {
  fcl::DefaultCollisionData<double> data;
  objects_->manager.collide(objects_->vehicle.get(), &data, fcl::DefaultCollisionFunction<double>);
  return data.result.isCollision();
}

double CollisionScene::clearance() const {
  if (objects_->obstacles.empty()) return std::numeric_limits<double>::infinity();
  if (vehicle_collides()) return 0.0;
  fcl::DefaultDistanceData<double> data;
  objects_->manager.distance(objects_->vehicle.get(), &data, fcl::DefaultDistanceFunction<double>);
  return std::max(0.0, data.result.min_distance);
}

}  // namespace quadplan
