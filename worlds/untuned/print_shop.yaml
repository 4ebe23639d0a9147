# Untuned (built after every fix the other worlds showed, and run once as it stands): a 15 × 9 m
# print shop. A press in the middle, paper racks on the north wall, a guillotine, a column; a
# paper stack, a trolley and a bin nobody mapped; the press operator walking north–south beside
# the press and a pallet truck pushed east–west along the south side. The mission calls at
# landmark P1 on the north wall, then docks at G1 on the east wall, facing west. See
# worlds/README.md.
name: print_shop
bounds: { min: [0.0, 0.0], max: [15.0, 9.0] }
obstacles:
  - polygon: [[4.0, 3.5], [7.0, 3.5], [7.0, 5.5], [4.0, 5.5]]       # the press
  - polygon: [[9.0, 7.8], [13.0, 7.8], [13.0, 9.0], [9.0, 9.0]]     # paper racks on the north wall
  - polygon: [[10.0, 2.0], [11.2, 2.0], [11.2, 3.0], [10.0, 3.0]]   # the guillotine
  - circle: { center: [8.8, 6.0], radius: 0.25 }                    # a column
unknown_obstacles:
  - polygon: [[2.2, 6.2], [2.8, 6.2], [2.8, 6.8], [2.2, 6.8]]       # a paper stack
  - polygon: [[12.4, 4.5], [13.0, 4.5], [13.0, 5.3], [12.4, 5.3]]   # a trolley
  - circle: { center: [13.5, 1.5], radius: 0.25 }                    # a bin
moving_obstacles:
  - circle: { center: [8.0, 1.0], radius: 0.25 }                     # the press operator
    waypoints: [[8.0, 1.0], [8.0, 7.2]]
    speed: 0.35
  - polygon: [[1.6, 0.9], [2.4, 0.9], [2.4, 1.5], [1.6, 1.5]]       # a pallet truck
    waypoints: [[2.0, 1.2], [9.0, 1.2]]
    speed: 0.3
landmarks:
  - { id: P1, position: [3.0, 8.95], normal_deg: 270 }    # north wall, facing south
  - { id: G1, position: [14.95, 3.0], normal_deg: 180 }   # east wall, facing west
points_of_interest:
  - { id: proofing_desk, position: [3.0, 7.95] }
  - { id: dispatch, position: [13.95, 3.0] }
robot:
  profile: sparta
  start: { x: 1.2, y: 3.0, heading_deg: 0 }
  odometry_error: 0.15
mission:
  goal_landmark: G1
  via: [P1]
  dock_distance: 1.0
