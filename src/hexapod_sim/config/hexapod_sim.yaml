# Parameters of the simulated undercarriage (the sim node), in ROS 2 param-file form.
# `hexapod_sim.config.load_sim_config(path)` reads this file without ROS; the sim node
# declares the same names with the same defaults.  Units: metres, seconds, radians.
sim_node:
  ros__parameters:
    # 'pybullet' (physics, DIRECT unless gui) or 'kinematic' (the walking model, no physics);
    # the sim node also takes 'trajectory' (kinematic bookkeeping, joints by a controller).
    backend: pybullet
    # Open PyBullet's GUI window; false keeps it headless (tests, CI).
    gui: false
    # Simulated seconds a step takes: lift-off, swing and body shift, touch-down.
    step_duration: 1.0
    # Simulated seconds the robot settles, holding its pose, after each step and after reset.
    settle_duration: 0.25
    # Height of the swing foot above the higher of its old and new footholds;
    # a negative value takes geometry.lift_height.
    lift_height: -1.0
    # Share of the step spent lifting, and again lowering, a swing foot (0 < f < 0.5).
    lift_fraction: 0.2
    # Fixed physics time step; the IK runs every control_every steps and contacts are
    # sampled every sense_every steps.
    time_step: 0.004166666666666667  # 1/240 s
    control_every: 2
    sense_every: 4
    # Position gain of the joint motors (PyBullet POSITION_CONTROL).
    position_gain: 0.1
    # Friction coefficient of the ground and the foot pads.
    friction: 1.0
    # Depth and height by which HOLE and OBSTACLE cells are lowered and raised in the
    # heightfield; 0 for generated terrains, whose elevation already has them.
    hole_depth: 0.0
    obstacle_height: 0.0
    # Whether every outcome says if the new stance is a deadlock (costs a model evaluation).
    detect_deadlock: true
    # A stance target further than this from its foot is refused (a stale decision).
    stance_tolerance: 0.03
    # The shared robot description (hexapod_planner.geometry.Geometry); every key optional.
    geometry:
      body_length: 0.7
      body_width: 0.24
      body_thickness: 0.06
      body_mass: 6.0
      mount_x: [0.3, 0.0, -0.3]
      mount_y: 0.12
      foot_y: 0.3
      workspace_length: 0.2
      workspace_offset_x: [0.0, 0.0, 0.0]
      lateral_reach: 0.04
      turn_outer_reach: 0.08
      foot_radius: 0.02
      max_step_height: 0.06
      max_foot_roughness: 0.03
      coxa_length: 0.05
      femur_length: 0.12
      tibia_length: 0.17
      coxa_mass: 0.08
      femur_mass: 0.12
      tibia_mass: 0.1
      standing_height: 0.12
      lift_height: 0.05
      stability_margin: 0.03
      safety_margin_cells: 1
      safety_margin: 0.02
