# ROS 2 parameters of the terrain node (hexapod_terrain terrain_node), with their defaults.
# Run: ros2 run hexapod_terrain terrain_node --ros-args --params-file <this file>
terrain_node:
  ros__parameters:
    # A map_server YAML file, or a generator spec: flat, rough, minefield, holes, stones or
    # mixed, optionally with parameters, e.g. 'minefield:density=2.0,radius=0.04'.
    # '' is the embedded default course, hexapod_terrain/data/mixed_course.yaml, which is
    # exactly what the spec 'mixed' with seed 7 generates.
    terrain: ''
    # Seed of a generated terrain; a seed written in the spec wins, a terrain file ignores it.
    seed: 7
    # Start pose override 'X,Y,YAW' (map frame, metres and radians); '' keeps the terrain's.
    start: ''
    # goal_x (double, metres) overrides the terrain's goal line; it defaults to .inf, which
    # keeps the terrain's, and is left out here so that the default stays in one place.
    #
    # There is no publish period: the node publishes the footprint map, elevation and
    # markers once per terrain on transient-local (latched) topics, so late subscribers
    # still receive them, and again whenever LoadMap swaps the terrain.
