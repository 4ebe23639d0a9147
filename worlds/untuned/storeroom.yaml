# Untuned (built after the hybrid plan was tuned, to test it on a layout it was not tuned on):
# a 12 × 9 m storeroom. Three racks run north–south; crates nobody mapped stand in the aisles;
# a trolley is pushed along the south wall. The robot starts in the north-east corner facing
# south and docks at G1 on the west wall, facing east. See worlds/README.md.
name: storeroom
bounds: { min: [0.0, 0.0], max: [12.0, 9.0] }
obstacles:
  - polygon: [[3.0, 2.5], [3.6, 2.5], [3.6, 7.0], [3.0, 7.0]]       # rack 1
  - polygon: [[6.0, 2.5], [6.6, 2.5], [6.6, 7.0], [6.0, 7.0]]       # rack 2
  - polygon: [[9.0, 2.5], [9.6, 2.5], [9.6, 7.0], [9.0, 7.0]]       # rack 3
unknown_obstacles:
  - polygon: [[4.4, 4.0], [5.0, 4.0], [5.0, 4.6], [4.4, 4.6]]       # a crate in aisle 1
  - polygon: [[7.6, 7.8], [8.3, 7.8], [8.3, 8.5], [7.6, 8.5]]       # a crate by the north wall
  - circle: { center: [10.6, 1.0], radius: 0.3 }                     # a drum
moving_obstacles:
  - polygon: [[8.0, 0.5], [8.8, 0.5], [8.8, 1.1], [8.0, 1.1]]       # a trolley along the south wall
    waypoints: [[8.4, 0.8], [4.0, 0.8]]
    speed: 0.3
landmarks:
  - { id: G1, position: [0.05, 5.0], normal_deg: 0 }      # west wall, facing east
points_of_interest:
  - { id: bench, position: [1.05, 5.0] }
robot:
  profile: sparta
  start: { x: 11.0, y: 8.0, heading_deg: -90 }
  odometry_error: 0.15
mission:
  goal_landmark: G1
  via: []
  dock_distance: 1.0
