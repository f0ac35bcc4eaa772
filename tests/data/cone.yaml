# A failure probability known in closed form: the vehicle hovers at the origin and one sphere
# 8 m away flies off at 2 m/s in a uniformly drawn direction. It hits the vehicle exactly when
# the direction lies within the cone of half-angle asin((0.8 + 0.3) / 8) round the line to it,
# so P(collision) = (1 - cos(asin(1.1 / 8))) / 2 = 0.0047491.
name: cone
seed: 5
episodes: 10
world:
  bounds: {min: [-30, -30, -30], max: [30, 30, 30]}  # m: no wall within reach
  physics_rate: 100  # Hz
  obstacles:
    count: 0
    placed:
      - {center: [8, 0, 0], radius: 0.8, motion: linear, speed: 2.0}
vehicle:
  start: [0, 0, 0]
  goal: [0, 0, 20]
  radius: 0.3
task:
  decision_rate: 5  # Hz
  max_steps: 30     # decisions (6 s: the sphere flies 12 m)
sensor: {rays: 6, range: 10.0}
planner: {kind: hover}
