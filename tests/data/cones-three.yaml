# Three failure modes known in closed form: tests/data/cone-far.yaml with three spheres, 16 m
# away along +x, +y and -z, each flying off at 4 m/s in its own uniformly drawn direction. Each
# hits the vehicle exactly when its direction lies within its own cone of half-angle
# asin(1.1 / 16), p = (1 - cos(asin(1.1 / 16))) / 2 = 0.0011830 each, independently, so
# P(collision) = 1 - (1 - p)^3 = 0.0035449. A search that tilts towards one sphere's cone
# underweights the other two.
name: cones-three
seed: 5
episodes: 10
world:
  bounds: {min: [-40, -40, -40], max: [40, 40, 40]}  # m: no wall within reach in 4.2 s
  physics_rate: 100  # Hz
  obstacles:
    count: 0
    placed:
      - {center: [16, 0, 0], radius: 0.8, motion: linear, speed: 4.0}
      - {center: [0, 16, 0], radius: 0.8, motion: linear, speed: 4.0}
      - {center: [0, 0, -16], radius: 0.8, motion: linear, speed: 4.0}
vehicle:
  start: [0, 0, 0]
  goal: [0, 0, 20]
  radius: 0.3
task:
  decision_rate: 5  # Hz
  max_steps: 21     # decisions (4.2 s)
sensor: {rays: 6, range: 10.0}
planner: {kind: hover}
