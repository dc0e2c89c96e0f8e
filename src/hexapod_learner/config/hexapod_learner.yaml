# Parameters of the learner node (hexapod_learner), ROS 2 parameter-file form.
# Read with hexapod_learner.config.load_learner_config(); the tools take it as --config.
# Nested sections become dotted parameter names (qlearning.alpha0, ...). Seeds: -1 = random.
learner_node:
  ros__parameters:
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
      temperature_decay: 0.9997  # b: L_k = max(Lmin, L0 b^k) after k decisions
      q_init: 0.0            # value of an entry never updated
      q_init_mode: constant  # constant (q_init) or heuristic (one-step reward, then a steady pace)
      q_init_pace: 0.1       # that steady pace, m per step
      goal_pace: 0.15        # with q_init_mode heuristic the goal line is worth a walk at this pace for ever
      temperature_schedule: global  # global (per decision, the source) or state (per visit of the key)
      learning: true
      seed: -1
    stochastic:              # Alg. 3: Q-learning with stochastic model explorations
      alpha0: 0.5
      n0: 20.0
      gamma: 0.9
      explorations: 17       # model explorations per stance (17 = every move of the default geometry)
      depth: 11              # steps of each exploration on the model (1 = one-step explorations)
      backups: 1             # backward update passes over a stance's explorations (1: the source)
      epsilon0: 0.5          # e0: initial exploration rate; e = e0 n0 / (n0 + n(p, r))
      epsilon_n0: 20.0       # n0 of the exploration rate
      switch_margin: 0.0     # leave the heuristic's move only for a Q larger by this much (0: greedy)
      q_init: 0.0
      q_init_mode: constant  # constant or heuristic, as for qlearning
      q_init_pace: 0.1
      goal_pace: 0.15
      successor_evaluation: true  # evaluate each explored successor in full for max Q
      learning: true
      seed: -1
    composed:                # Fig. 5: T-map on basic terrain, Q-learning on complex terrain
      complexity_threshold: 0.05  # terrain complexity ahead at or above which Q-learning decides
      complex_method: stochastic  # stochastic (Alg. 3) or qlearning (Alg. 2)
      exploration_depth: 4   # depth of the Alg. 3 learner's explorations here (overrides stochastic.depth)
      explorations: 4        # explorations per stance here, moves of largest Q first (overrides stochastic.explorations)
      exploration_epsilon0: 0.0  # e0 of those explorations (0: greedy after the first move)
      switch_margin: 0.05    # leave the heuristic's move only for a Q larger by this much
      learner_q_init_mode: heuristic  # how the learner here values untried entries (overrides its q_init_mode)
      learner_alpha0: 1.0    # a0 of the learner here (overrides its alpha0)
      learner_backups: 1     # update passes over its explorations (overrides its backups)
      fast_explorations: true  # one-step explorations scored from the table, no successor evaluation
      safe_switch: true      # leave the heuristic's move only where the model shows no step lost (policies/safe.py)
      ahead: 0.8             # length of the region ahead of the body that is measured, m
      half_width: 0.45       # its half-width, m
    oracle:
      horizon: 11            # K, the source's step cycle
      max_states: 200000     # stances kept per search level; beyond it a beam (a lower bound)
      prune_dominated: false # heuristic pruning (result then a lower bound)
      replan: false          # plan at every stance, take the first move (the receding-horizon oracle)
    tripod:
      fixed_footholds: true  # classic cyclic gait: swing feet to the front of their workspace
    random:
      seed: -1
