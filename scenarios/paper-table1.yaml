# The seed paper's Table 1 experiment (scenarios/paper.yaml's setting: the quadrotor starts at
# the origin of a 20 m cube with 30 static random spheres and flies to a random goal at least
# 8 m away, 100 episodes), comparing its tree searches, its learned planners and ours. Run:
#   build/bin/quadplan bench scenarios/paper-table1.yaml --threads 2
name: paper-table1
seed: 1
episodes: 100
world:
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}  # m
  physics_rate: 100                                  # Hz
  map_resolution: 0.2                                # m
  obstacles:
    count: 30
    radius: [0.5, 1.2]        # m
    clearance: 2.0            # m kept free around start and goal
    motion: static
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
# The planners compared, on exactly the same 100 episodes. Budgets count planning-model steps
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
  # The seed's learned rows: DQN with three networks and PPO with three, trained on
  # scenarios/paper.yaml's setting by tools/train-models (episodes from a training seed stream,
  # never these 100).
  - {label: dqn-mlp, kind: dqn, model: models/dqn-mlp.pt}
  - {label: dqn-dueling, kind: dqn, model: models/dqn-dueling.pt}
  - {label: dqn-ego_attention, kind: dqn, model: models/dqn-ego_attention.pt}
  - {label: ppo-cnn, kind: ppo, model: models/ppo-cnn.pt}
  - {label: ppo-vae, kind: ppo, model: models/ppo-vae.pt}
  - {label: ppo-dueling, kind: ppo, model: models/ppo-dueling.pt}
  # The seed's proposed hybrid: a depth-2 (and depth-1) look-ahead on the planning model with
  # dqn-mlp's Q-values at the leaves.
  - {label: hybrid-d2, kind: hybrid, depth: 2, model: models/dqn-mlp.pt}
  - {label: hybrid-d1, kind: hybrid, depth: 1, model: models/dqn-mlp.pt}
  # Not the seed's: opd-21000 (ramped inside the safety distance) distilled by DAgger into a ppo
  # ego_attention network (obstacles and the box's walls as tokens, with their closest approach),
  # trained on scenarios/paper.yaml by tools/train-models distil.
  - {label: distil, kind: ppo, model: models/distil.pt}
  # Not the seed's: opd-7000 whose model ramps the reward inside the safety distance (and keeps the
  # walls at that margin) rather than the seed's 0 there (docs/planners.md).
  - {label: opd-7000-ramp, kind: opd, budget: 7000, gamma: 0.9, inside_safety: ramp}
