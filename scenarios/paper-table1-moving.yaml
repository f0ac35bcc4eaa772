# The seed paper's Table 1 experiment with moving obstacles: scenarios/paper-table1.yaml with 25
# random spheres moving in straight lines at 0.2-1 m/s (bouncing off the walls), one orbiting and
# one random-walking, 100 episodes. Run:
#   build/bin/quadplan bench scenarios/paper-table1-moving.yaml --threads 2
name: paper-table1-moving
seed: 1
episodes: 100
world:
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}  # m
  physics_rate: 100                                  # Hz
  map_resolution: 0.2                                # m
  obstacles:
    count: 25
    radius: [0.5, 1.2]        # m
    clearance: 2.0            # m kept free around start and goal
    motion: linear            # of the random spheres, bouncing off the walls
    speed: [0.2, 1.0]         # m/s
    orbit_radius: 2.0         # m
    walk_time_constant: 1.0   # s
    placed:
      - {center: [4, 0, 0], radius: 1.0, motion: orbit, speed: 0.6}
      - {center: [-4, 3, 2], radius: 0.8, motion: random_walk, speed: 0.8}
vehicle:
  start: [0, 0, 0]
  goal: random                # uniform in the bounds, at least min_goal_distance from the start
  min_goal_distance: 8.0      # m
  radius: 0.3                 # m
  mass: 1.0                   # kg
  friction: [0.3, 0.3, 0.3]   # 1/s per axis
  beta: 1.0                   # m/s^2 per unit action
task:
  decision_rate: 5            # Hz
  max_steps: 150              # decisions (30 s)
  goal_tolerance: 0.5         # m
  safety_distance: 1.0        # m
sensor: {rays: 26, range: 10.0}
# The planners compared, on exactly the same 100 episodes (moving obstacles). Budgets count planning-model steps
# (budget / 7 expansions), as rl-agents does.
compare:
  # The seed's row 1: Leurent et al. 2020's robust-adaptive planner; friction theta unknown to it
  # (prior box [0.1, 0.5] per axis, estimated online), OPD on the worst case of the interval.
  - {label: robust, kind: robust, budget: 7000, gamma: 0.9, theta_min: 0.1, theta_max: 0.5}
  # The same on the point estimate of theta.
  - {label: robust-nominal, kind: robust, budget: 7000, gamma: 0.9, mode: nominal}
  # The seed's row 2: uniform look-ahead with OctoMap free distance.
  - {label: uniform-map, kind: uniform, depth: 3, gamma: 0.9, clearance: map}
  - {label: uniform, kind: uniform, depth: 3, gamma: 0.9}
  - {label: opd-700, kind: opd, budget: 700, gamma: 0.9}
  - {label: opd-7000, kind: opd, budget: 7000, gamma: 0.9}
  - {label: opd-21000, kind: opd, budget: 21000, gamma: 0.9}
  - {label: mcts-7000, kind: mcts, budget: 7000, gamma: 0.9}
  # Not the seed's: opd-21000 (ramped inside the safety distance) distilled by DAgger into a ppo
  # ego_attention network, whose tokens carry every obstacle's velocity and closest approach (and
  # the walls), trained on this scenario's setting (training episodes, never these 100) by
  # tools/train-models distil-moving.
  - {label: distil-moving, kind: ppo, model: models/distil-moving.pt}
  # Not the seed's: opd-7000 whose model ramps the reward inside the safety distance (and keeps the
  # walls at that margin) rather than the seed's 0 there (docs/planners.md).
  - {label: opd-7000-ramp, kind: opd, budget: 7000, gamma: 0.9, inside_safety: ramp}
