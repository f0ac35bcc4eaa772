# A rarer failure known in closed form (tests/data/cone.yaml's, twice as far): the vehicle
# hovers at the origin and one sphere 16 m away flies off at 4 m/s in a uniformly drawn
# direction. It hits the vehicle exactly when the direction lies within the cone of half-angle
# asin((0.8 + 0.3) / 16) round the line to it, so
# P(collision) = (1 - cos(asin(1.1 / 16))) / 2 = 0.0011830.
# 4.2 s is enough for every hit (the farthest contact is at sqrt(16^2 - 1.1^2) = 15.96 m, 3.99 s)
# and the sphere stays 6 m inside the bounds (16 + 16.8 + 0.8 < 40), so no wall reflects it.
name: cone-far
seed: 5
episodes: 10
world:
  bounds: {min: [-40, -40, -40], max: [40, 40, 40]}  # m
  physics_rate: 100  # Hz
  obstacles:
    count: 0
    placed:
      - {center: [16, 0, 0], radius: 0.8, motion: linear, speed: 4.0}
vehicle:
  start: [0, 0, 0]
  goal: [0, 0, 20]
  radius: 0.3
task:
  decision_rate: 5  # Hz
  max_steps: 21     # decisions (4.2 s: the sphere flies 16.8 m)
sensor: {rays: 6, range: 10.0}
planner: {kind: hover}
