# A 20 × 14 m hall full of crates and shelving, with more clutter that is not on the map and
# three things that move (two people and a cart). Landmark L1 on the east wall is the goal; L2 on
# the north face of crate 7 is a spare site for landmark placement. See worlds/README.md.
name: cluttered_hall
bounds: { min: [0.0, 0.0], max: [20.0, 14.0] }
obstacles:
  - polygon: [[3.0, 3.0], [4.5, 3.0], [4.5, 4.2], [3.0, 4.2]]                 # 1 crate
  - polygon: [[3.0, 7.0], [4.2, 7.0], [4.2, 8.5], [3.0, 8.5]]                 # 2 crate
  - polygon: [[3.0, 11.0], [4.5, 11.0], [4.5, 12.0], [3.0, 12.0]]             # 3 crate
  - polygon: [[7.0, 1.0], [7.6, 1.0], [7.6, 5.0], [7.0, 5.0]]                 # 4 shelving
  - polygon: [[7.0, 9.0], [7.6, 9.0], [7.6, 13.0], [7.0, 13.0]]               # 5 shelving
  - circle: { center: [10.0, 7.0], radius: 0.4 }                               # 6 pillar
  - polygon: [[12.0, 3.0], [13.5, 3.0], [13.5, 4.5], [12.0, 4.5]]             # 7 crate (L2 on it)
  - polygon: [[12.0, 9.5], [13.5, 9.5], [13.5, 11.0], [12.0, 11.0]]           # 8 crate
  - polygon: [[15.5, 5.5], [16.1, 5.5], [16.1, 8.5], [15.5, 8.5]]             # 9 shelving
  - polygon: [[9.0, 11.5], [11.0, 11.5], [11.0, 12.2], [9.7, 12.2], [9.7, 14.0], [9.0, 14.0]]  # 10 L-shaped counter
  - polygon: [[17.5, 9.6], [18.0, 9.9], [18.0, 10.5], [17.5, 10.8], [17.0, 10.5], [17.0, 9.9]]  # 11 hexagonal column
  - polygon: [[16.5, 0.0], [19.0, 0.0], [19.0, 1.2], [16.5, 1.2]]             # 12 workbench on the south wall
unknown_obstacles:
  - polygon: [[5.2, 5.2], [5.9, 5.2], [5.9, 5.9], [5.2, 5.9]]                 # 1 box
  - circle: { center: [9.5, 3.5], radius: 0.35 }                               # 2 drum
  - polygon: [[14.0, 6.2], [14.8, 6.4], [14.3, 7.2]]                           # 3 wedge
  - polygon: [[10.5, 9.0], [11.1, 9.0], [11.1, 9.6], [10.5, 9.6]]             # 4 box
  - circle: { center: [17.5, 4.5], radius: 0.3 }                               # 5 bin
  - polygon: [[1.0, 9.5], [1.8, 9.5], [1.8, 10.1], [1.0, 10.1]]               # 6 trolley
moving_obstacles:
  - circle: { center: [6.0, 9.5], radius: 0.25 }     # a person pacing beside shelving 5
    waypoints: [[6.0, 9.5], [6.0, 13.0]]
    speed: 0.3
  - circle: { center: [8.5, 6.2], radius: 0.25 }     # a person crossing the middle of the hall
    waypoints: [[8.5, 6.2], [13.5, 6.2]]
    speed: 0.4
  - polygon: [[12.7, 12.6], [13.3, 12.6], [13.3, 13.0], [12.7, 13.0]]   # a cart along the north wall
    waypoints: [[13.0, 12.8], [18.5, 12.8], [18.5, 12.0]]
    speed: 0.5
landmarks:
  - { id: L1, position: [19.95, 7.0], normal_deg: 180 }     # east wall, facing west
  - { id: L2, position: [12.75, 4.55], normal_deg: 90 }     # north face of crate 7
points_of_interest:
  - { id: loading_bay, position: [18.9, 7.0] }
  - { id: crate_store, position: [12.75, 5.6] }
robot:
  profile: sparta
  start: { x: 1.5, y: 1.5, heading_deg: 0 }
  odometry_error: 0.18
mission:
  goal_landmark: L1
  via: []
  dock_distance: 1.0
