# Random walkers for adaptive stress testing (quadplan stress --method ast): the vehicle crosses
# the box from one face to the other (start and goal fixed, as in crossing.yaml) while 6 spheres
# wander by Ornstein-Uhlenbeck random walks, whose noise is drawn while flying. Chosen, before any
# search ran on it, as crossing's layout with its spheres walking: opd-700 fails in under 2% of
# random episodes (docs/stress-testing.md has the measured fraction).
#   build/bin/quadplan stress scenarios/walkers.yaml --method ast --episodes 1000 --threads 2
name: walkers
seed: 13
episodes: 100
world:
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}  # m
  physics_rate: 100                                  # Hz
  obstacles:
    count: 3
    radius: [0.5, 1.0]         # m
    clearance: 2.0             # m kept free around start and goal
    motion: random_walk        # bouncing off the walls
    speed: [0.3, 1.0]          # m/s, each walk's cap (as crossing's spheres)
    walk_time_constant: 1.0    # s
vehicle:
  start: [-8, 0, 0]
  goal: [8, 0, 0]
  radius: 0.3                # m
  friction: [0.3, 0.3, 0.3]  # 1/s per axis
  beta: 1.0                  # m/s^2 per unit action
task:
  decision_rate: 5     # Hz
  max_steps: 150       # decisions (30 s)
  goal_tolerance: 0.5  # m
sensor: {rays: 26, range: 10.0}
planner: {kind: opd, budget: 700, gamma: 0.9}
