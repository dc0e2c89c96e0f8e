# Chosen by hexapod_tune (trial 0 of 6, score -1.312 steps against the heuristic)
# on ditches,clusters seeds 100-103 only; the suite settings with the tuned ones on top.
learner_node:
  ros__parameters:
    composed:
      exploration_depth: 4
      exploration_epsilon0: 0.0
      explorations: 4
      learner_alpha0: 1.0
      learner_backups: 1
      switch_margin: 0.05
    qlearning:
      q_init_mode: heuristic
      temperature_decay: 0.99
      temperature_schedule: state
    stochastic:
      alpha0: 1.0
      backups: 2
      depth: 11
      epsilon0: 0.0
      explorations: 17
      q_init_mode: heuristic
      switch_margin: 0.03
