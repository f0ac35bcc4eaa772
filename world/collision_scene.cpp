#include "world/collision_scene.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <limits>

namespace quadplan {

struct CollisionScene::Objects {
  Objects() {
    // FCL re-balances by reinserting this many leaves after every update() (default 10): with a
    // few dozen spheres that was a third of a physics step. Queries stay exact whatever the
    // tree's shape, and FCL still rebuilds it top-down once it grows 10 levels too deep.
    manager.tree_incremental_balance_pass = 1;
  }
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::unique_ptr<fcl::CollisionObjectd> vehicle;
  // The exact spheres (narrow phase) and their enlarged stand-ins in the manager (broad phase);
  // a proxy's user data points at its exact sphere.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> proxies;
  std::vector<Eigen::Vector3d> fitted;  // proxy centres
  std::vector<bool> moving;
  std::vector<fcl::CollisionObjectd*> refit;  // scratch, reserved at reset
  long long refits = 0;
  // Answers for the current update; computed on first ask.
  mutable bool collides_known = false;
  mutable bool collides = false;
  mutable bool clearance_known = false;
  mutable double clearance = 0.0;
};

namespace {

const fcl::CollisionObjectd& exact(fcl::CollisionObjectd* o) {
  return *static_cast<const fcl::CollisionObjectd*>(o->getUserData());
}

// The broad phase hands over (proxy, vehicle) pairs; the exact spheres decide.
struct CollideData {
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  bool hit = false;
};

bool collide_exact(fcl::CollisionObjectd* proxy, fcl::CollisionObjectd* vehicle, void* data) {
  auto& d = *static_cast<CollideData*>(data);
  d.result.clear();
  fcl::collide(&exact(proxy), vehicle, d.request, d.result);
  d.hit = d.result.isCollision();
  return d.hit;  // true stops the search
}

struct DistanceData {
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  double min = std::numeric_limits<double>::max();
};

bool distance_exact(fcl::CollisionObjectd* proxy, fcl::CollisionObjectd* vehicle, void* data,
                    double& dist) {
  auto& d = *static_cast<DistanceData*>(data);
  d.result.clear();
  fcl::distance(&exact(proxy), vehicle, d.request, d.result);
  d.min = std::min(d.min, d.result.min_distance);
  dist = d.min;  // a proxy contains its sphere, so its box never prunes a nearer sphere
  return dist <= 0;
}

}  // namespace

CollisionScene::CollisionScene(const CollisionSceneConfig& config)
    : config_(config), objects_(std::make_unique<Objects>()) {}
CollisionScene::~CollisionScene() = default;

void CollisionScene::reset(double vehicle_radius, const Eigen::Vector3d& vehicle,
                           const std::vector<Obstacle>& obstacles) {
  Objects& s = *objects_;
  s.manager.clear();
  s.obstacles.clear();
  s.proxies.clear();
  s.fitted.clear();
  s.moving.clear();
  s.refit.clear();
  s.refit.reserve(obstacles.size());
  s.refits = 0;
  s.vehicle =
      std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(vehicle_radius));
  s.vehicle->setTranslation(vehicle);
  s.vehicle->computeAABB();
  std::vector<fcl::CollisionObjectd*> raw;
  for (const Obstacle& o : obstacles) {
    auto object = std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(o.radius));
    object->setTranslation(o.center);
    object->computeAABB();
    const double margin = o.moves() ? config_.margin : 0.0;
    auto proxy =
        std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(o.radius + margin));
    proxy->setTranslation(o.center);
    proxy->computeAABB();
    proxy->setUserData(object.get());
    raw.push_back(proxy.get());
    s.fitted.push_back(o.center);
    s.moving.push_back(o.moves());
    s.obstacles.push_back(std::move(object));
    s.proxies.push_back(std::move(proxy));
  }
  s.manager.registerObjects(raw);
  s.manager.setup();
  s.collides_known = s.clearance_known = false;
}

void CollisionScene::update(const Eigen::Vector3d& vehicle,
                            const std::vector<Obstacle>& obstacles) {
  Objects& s = *objects_;
  s.vehicle->setTranslation(vehicle);
  s.vehicle->computeAABB();
  s.refit.clear();
  const double margin2 = config_.margin * config_.margin;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (!s.moving[i]) continue;
    s.obstacles[i]->setTranslation(obstacles[i].center);  // the narrow phase reads the transform
    if ((obstacles[i].center - s.fitted[i]).squaredNorm() <= margin2) continue;
    s.fitted[i] = obstacles[i].center;
    s.proxies[i]->setTranslation(obstacles[i].center);
    s.proxies[i]->computeAABB();
    s.refit.push_back(s.proxies[i].get());
  }
  if (!s.refit.empty()) {
    s.manager.update(s.refit);
    s.refits += static_cast<long long>(s.refit.size());
  }
  s.collides_known = s.clearance_known = false;
}

bool CollisionScene::vehicle_collides() const {
  Objects& s = *objects_;
  if (!s.collides_known) {
    CollideData data;
    s.manager.collide(s.vehicle.get(), &data, collide_exact);
    s.collides = data.hit;
    s.collides_known = true;
  }
  return s.collides;
}

double CollisionScene::clearance() const {
  Objects& s = *objects_;
  if (s.clearance_known) return s.clearance;
  if (s.obstacles.empty()) {
    s.clearance = std::numeric_limits<double>::infinity();
  } else if (vehicle_collides()) {
    s.clearance = 0.0;
  } else {
    DistanceData data;
    s.manager.distance(s.vehicle.get(), &data, distance_exact);
    s.clearance = std::max(0.0, data.min);
  }
  s.clearance_known = true;
  return s.clearance;
}

long long CollisionScene::refits() const {
  return objects_->refits;
}

}  // namespace quadplan
