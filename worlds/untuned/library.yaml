# Untuned (built at the end, after every fix, and reported as it first ran): a 16 × 10 m
# library. Three runs of shelving east–west, a reading table and a column; a book cart, a chair
# and a box nobody mapped; a reader walking the aisle between the first two runs and the
# librarian walking north–south across the east side. The mission calls at landmark R1 on the
# west wall, then docks at G1 on the east wall, facing west. See worlds/README.md.
name: library
bounds: { min: [0.0, 0.0], max: [16.0, 10.0] }
obstacles:
  - polygon: [[3.0, 2.0], [9.0, 2.0], [9.0, 2.6], [3.0, 2.6]]       # shelving run 1
  - polygon: [[3.0, 4.5], [9.0, 4.5], [9.0, 5.1], [3.0, 5.1]]       # shelving run 2
  - polygon: [[3.0, 7.0], [9.0, 7.0], [9.0, 7.6], [3.0, 7.6]]       # shelving run 3
  - polygon: [[11.0, 6.0], [13.5, 6.0], [13.5, 7.2], [11.0, 7.2]]   # a reading table
  - circle: { center: [11.5, 3.0], radius: 0.3 }                    # a column
unknown_obstacles:
  - polygon: [[1.0, 3.2], [1.5, 3.2], [1.5, 3.8], [1.0, 3.8]]       # a book cart
  - circle: { center: [12.2, 5.3], radius: 0.25 }                    # a chair
  - polygon: [[0.2, 5.6], [0.7, 5.6], [0.7, 6.1], [0.2, 6.1]]       # a box by the west wall
moving_obstacles:
  - circle: { center: [2.0, 3.55], radius: 0.25 }                    # a reader in the aisle
    waypoints: [[2.0, 3.55], [8.8, 3.55]]
    speed: 0.35
  - circle: { center: [10.5, 0.8], radius: 0.25 }                    # the librarian
    waypoints: [[10.5, 0.8], [10.5, 9.2]]
    speed: 0.4
landmarks:
  - { id: R1, position: [0.05, 8.5], normal_deg: 0 }      # west wall, facing east
  - { id: G1, position: [15.95, 5.0], normal_deg: 180 }   # east wall, facing west
points_of_interest:
  - { id: returns, position: [1.05, 8.5] }
  - { id: issue_desk, position: [14.95, 5.0] }
robot:
  profile: sparta
  start: { x: 1.2, y: 1.2, heading_deg: 90 }
  odometry_error: 0.15
mission:
  goal_landmark: G1
  via: [R1]
  dock_distance: 1.0
