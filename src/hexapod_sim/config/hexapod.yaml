# The parameter file of the whole graph: one section per node (ROS 2 param-file form).
# Used by `hexapod_launch` (plain Python) and `ros2 launch hexapod_sim hexapod.launch.py`.
# The geometry and the table discretisation must agree across planner, learner and sim:
# give all three the same geometry_file (and the same p_levels / r_levels).  Their
# placement_tolerance (m kept beyond the safety margin for where the feet really land) is
# not set here: hexapod_launch and hexapod.launch.py give all three the backend's measured
# figure (kinematic 0, pybullet 0.01; docs/safety.md).
terrain_node:
  ros__parameters:
    # map_server YAML or generator spec (e.g. minefield:density=6); '' = the embedded mixed course.
    terrain: ''
    # Seed of a generated terrain.
    seed: 7
    # Start pose override 'X,Y,YAW' (map frame); '' keeps the terrain's.
    start: ''
planner_node:
  ros__parameters:
    geometry_file: ''
    p_levels: 4
    r_levels: 5
    reward_exponent: 1.0
learner_node:
  ros__parameters:
    # Decide as soon as a new leg state arrives (false: only on /hexapod/decide_now).
    auto_decide: true
    geometry_file: ''
    p_levels: 4
    r_levels: 5
    reward_exponent: 1.0
    # heuristic, tmap, q (Alg. 2), q3 (Alg. 3), composed, tripod, random or oracle.
    method: composed
    # Table file loaded at start and written on save/shutdown ('' = start empty, never save).
    table: ''
    # Learn online from the steps made (the learning on/off service flips it).
    learning: true
    tmap:
      # Store the heuristic's decision on a T-map miss (Alg. 1's T(p, r, t) += 1).
      learning: true
    qlearning:               # Alg. 2: online Q-learning with Boltzmann exploration
      alpha0: 0.5            # a0: initial learning rate; a = a0 n0 / (n0 + n(p, r, t))
      n0: 20.0               # n0 of the learning rate
      gamma: 0.9             # g: discount of the next stance's value
      temperature0: 0.3      # L0: initial Boltzmann temperature (reward units, metres)
      temperature_min: 0.001  # Lmin
      temperature_decay: 0.95  # b: L = max(Lmin, L0 b^n) after n visits of the state key (below)
      q_init: 0.0            # value of an entry never updated
      # The main job's learners start from the heuristic's one-step value and Alg. 2
      # explores per state (issue 10); constant / global reproduce the source.
      q_init_mode: heuristic
      temperature_schedule: state
      learning: true
      seed: -1
    stochastic:              # Alg. 3: Q-learning with stochastic model explorations
      # The held-out suite's Alg. 3 settings (issue 10, chosen on validation seeds); the
      # source's are alpha0 0.5, backups 1, epsilon0 0.5, switch_margin 0.
      alpha0: 1.0            # a0: the model is deterministic, so an update replaces the old value
      n0: 20.0
      gamma: 0.9
      explorations: 17       # model explorations per stance (17 = every move of the default geometry)
      depth: 11              # steps of each exploration on the model (1 = one-step explorations)
      backups: 2             # backward update passes over a stance's explorations (1: the source)
      epsilon0: 0.0          # e0: initial exploration rate; e = e0 n0 / (n0 + n(p, r)) (0: greedy after the first move)
      epsilon_n0: 20.0       # n0 of the exploration rate
      switch_margin: 0.03    # leave the heuristic's move only for a Q larger by this much (0: greedy)
      q_init: 0.0
      q_init_mode: heuristic
      learning: true
      seed: -1
    composed:                # Fig. 5: T-map on basic terrain, Q-learning on complex terrain
      complexity_threshold: 0.05  # terrain complexity ahead at or above which Q-learning decides
      complex_method: stochastic  # stochastic (Alg. 3) or qlearning (Alg. 2)
      exploration_depth: 4   # the learner here explores 4 steps deep ...
      explorations: 4        # ... from the 4 moves of largest Q ...
      exploration_epsilon0: 0.0  # ... greedily after the first move ...
      switch_margin: 0.05    # ... and leaves the heuristic's move only for a Q larger by this
      safe_switch: true      # ... and where the model shows the heuristic's walk from there no longer
      ahead: 0.8             # length of the region ahead of the body that is measured, m
      half_width: 0.45       # its half-width, m
    oracle:
      horizon: 11            # K, the source's step cycle
      max_states: 200000     # stances kept per search level; beyond it a beam (a lower bound)
      prune_dominated: false # heuristic pruning (result then a lower bound)
    tripod:
      fixed_footholds: true  # classic cyclic gait: swing feet to the front of their workspace
    random:
      seed: -1
sim_node:
  ros__parameters:
    # pybullet (physics, headless unless gui), kinematic (the walking model, no physics) or
    # trajectory (send /hexapod/joint_trajectory to a controller, wait for its joint states).
    backend: pybullet
    gui: false
    # Steps executed before the node stops executing.
    max_steps: 200
    # Simulated seconds per step and of settling after it.
    step_duration: 1.0
    settle_duration: 0.25
    # Swing foot lift (m); negative: the geometry's.
    lift_height: -1.0
    geometry_file: ''
    # Camera frames (PNG) of a PyBullet walk go here ('' = none); the launcher makes the GIF.
    frames_dir: ''
    frame_interval: 0.5
    # Walk the planner's route (/hexapod/route) segment by segment, turning in place where
    # segments meet; false walks one straight line (hexapod_launch --straight).
    follow_route: true
    # trajectory backend: seconds the controller's joint states may take to reach a step's end.
    feedback_timeout: 5.0
# The map built from the sim's sensors (map:=sensed only; hexapod_launch --map sensed).  What
# it assumes of the field (the survey) and of the detector; the defaults match the sim's
# detector and the densest field (docs/sensing.md).  Every node's `map` parameter (known or
# sensed) is given by the launchers, not set here.
mapping_node:
  ros__parameters:
    prior_density: 16.0          # expected mines per m^2 of unswept ground
    max_mine_radius: 0.06        # largest mine radius of the field, m
    risk_per_foothold: 0.0001    # bound on a true mine within the margin of a foot pad
    detection_probability: 0.98  # Pd
    position_sigma: 0.01         # m, per axis
    false_alarm_rate: 0.5        # per m^2 and sweep
