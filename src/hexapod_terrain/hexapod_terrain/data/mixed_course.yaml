# Terrain map in the ROS map_server format; the elevation_*, class_image, mines,
# start, goal_x, name and metadata keys are read by hexapod_terrain only.
image: mixed_course_map.png
mode: trinary
resolution: 0.02
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
elevation_image: mixed_course_elevation.png
elevation_scale: 2.5778494993008875e-06
elevation_offset: -0.11347147822380066
class_image: mixed_course_classes.png
mines:
- [4.0057, 0.2512, 0.04]
- [3.1563, 0.4375, 0.04]
- [3.2506, 0.9653, 0.04]
- [3.7376, 0.7939, 0.04]
- [3.4963, 0.6589, 0.04]
- [3.6213, 0.2279, 0.04]
- [4.212, 1.0172, 0.04]
- [4.2691, 0.2624, 0.04]
- [3.851, 0.813, 0.04]
- [3.7374, 0.4465, 0.04]
name: mixed:seed=7
start: [0.45, 0.61, 0.0]
goal_x: 6.75
metadata:
  generator: mixed
  params: {amplitude: 0.02, correlation: 0.15, mine_density_min: 2.0, mine_density_max: 8.0, mine_radius: 0.04,
    feature_density: 6.0, radius_min: 0.04, radius_max: 0.08, depth: 0.1, rubble: 0.5, height: 0.05,
    passable: true, block_length: 0.5, block_offset: 0.2, length: 6.0, width: 1.2, resolution: 0.02,
    seed: 7, ditch_stretch: 1.2}
  mines: {placed: 10, redrawn: 3, dropped: 0}
  features: {placed: 8, redrawn: 3, dropped: 0}
  blocked_stretch: [4.8, 5.3, 0.81]
  sections:
  - name: flat
    x: [0.0, 2.0]
  - name: rough
    x: [2.0, 2.8]
  - name: minefield
    x: [2.8, 4.4]
  - name: rubble_and_holes
    x: [4.4, 5.55]
  - name: ditches
    x: [5.55, 6.75]
  - name: finish
    x: [6.75, 7.2]
  ditches: {shift: 0.3118, length: 1.2}
