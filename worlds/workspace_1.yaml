# The dissertation's test room (after fig. 3.6): a 10 × 8 m laboratory with a few boxes the robot
# knows about, two it does not, and landmark L1 on the east wall. The robot starts in the
# south-west corner and docks 1 m in front of L1. See worlds/README.md.
name: workspace_1
bounds: { min: [0.0, 0.0], max: [10.0, 8.0] }
obstacles:                       # the prior map
  - polygon: [[2.5, 1.5], [3.5, 1.5], [3.5, 2.5], [2.5, 2.5]]      # box A
  - polygon: [[4.5, 5.0], [5.5, 5.0], [5.5, 6.0], [4.5, 6.0]]      # box B
  - polygon: [[7.0, 0.0], [8.2, 0.0], [8.2, 0.8], [7.0, 0.8]]      # bench against the south wall
  - circle: { center: [2.0, 6.0], radius: 0.3 }                     # pillar
unknown_obstacles:               # not in the prior map: found by the sonars and IR on the way
  - polygon: [[6.5, 3.2], [7.1, 3.2], [7.1, 3.8], [6.5, 3.8]]      # a crate across the direct route
  - circle: { center: [4.6, 3.2], radius: 0.35 }                    # a waste bin
landmarks:
  - { id: L1, position: [9.95, 4.0], normal_deg: 180 }             # on the east wall, facing west
points_of_interest:
  - { id: dock, position: [8.95, 4.0] }
robot:
  profile: sparta
  start: { x: 1.0, y: 1.0, heading_deg: 0 }
  odometry_error: 0.15
mission:
  goal_landmark: L1
  via: []
  dock_distance: 1.0
