# A rare failure known in closed form (tests/data/cone.yaml's, far and small): the vehicle
# (radius 0.1 m) hovers at the origin and one sphere (radius 0.1 m) 32 m away flies off at 8 m/s
# in a uniformly drawn direction. It hits the vehicle exactly when the direction lies within the
# cone of half-angle asin(0.2 / 32) round the line to it, so
# P(collision) = (1 - cos(asin(0.2 / 32))) / 2 = 9.7657e-6.
# 4.2 s is enough for every hit (the farthest contact is at 32.0 m, 4.0 s) and the sphere stays
# inside the bounds (32 + 33.6 + 0.1 < 80), so no wall reflects it.
name: cone-rare
seed: 5
episodes: 10
world:
  bounds: {min: [-80, -80, -80], max: [80, 80, 80]}  # m
  physics_rate: 100  # Hz
  obstacles:
    count: 0
    placed:
      - {center: [32, 0, 0], radius: 0.1, motion: linear, speed: 8.0}
vehicle:
  start: [0, 0, 0]
  goal: [0, 0, 20]
  radius: 0.1
task:
  decision_rate: 5  # Hz
  max_steps: 21     # decisions (4.2 s: the sphere flies 33.6 m)
sensor: {rays: 6, range: 10.0}
planner: {kind: hover}
