# Untuned (built at the end, after every fix, and reported as it first ran): a 14 × 10 m staff
# canteen. Four tables, a serving counter on the north wall and a column; a chair, a trolley and
# a bin nobody mapped; a diner walking east–west between the tables and the cook walking along
# the counter. The mission calls at landmark K1 on the south wall, then docks at G1 on the east
# wall, facing west. See worlds/README.md.
name: canteen
bounds: { min: [0.0, 0.0], max: [14.0, 10.0] }
obstacles:
  - polygon: [[3.0, 3.0], [4.2, 3.0], [4.2, 3.8], [3.0, 3.8]]       # table 1
  - polygon: [[3.0, 6.5], [4.2, 6.5], [4.2, 7.3], [3.0, 7.3]]       # table 2
  - polygon: [[7.0, 3.0], [8.2, 3.0], [8.2, 3.8], [7.0, 3.8]]       # table 3
  - polygon: [[7.0, 6.5], [8.2, 6.5], [8.2, 7.3], [7.0, 7.3]]       # table 4
  - polygon: [[9.5, 8.8], [13.5, 8.8], [13.5, 10.0], [9.5, 10.0]]   # the serving counter
  - circle: { center: [10.5, 5.0], radius: 0.3 }                    # a column
unknown_obstacles:
  - circle: { center: [5.6, 2.2], radius: 0.25 }                     # a chair
  - polygon: [[11.5, 2.0], [12.3, 2.0], [12.3, 2.6], [11.5, 2.6]]   # a trolley
  - circle: { center: [1.0, 8.8], radius: 0.25 }                     # a bin
moving_obstacles:
  - circle: { center: [1.5, 5.0], radius: 0.25 }                     # a diner
    waypoints: [[1.5, 5.0], [9.5, 5.0]]
    speed: 0.4
  - circle: { center: [9.0, 8.2], radius: 0.25 }                     # the cook
    waypoints: [[9.0, 8.2], [13.5, 8.2]]
    speed: 0.3
landmarks:
  - { id: K1, position: [9.0, 0.05], normal_deg: 90 }     # south wall, facing north
  - { id: G1, position: [13.95, 5.5], normal_deg: 180 }   # east wall, facing west
points_of_interest:
  - { id: tray_return, position: [9.0, 1.05] }
  - { id: service_hatch, position: [12.95, 5.5] }
robot:
  profile: sparta
  start: { x: 1.2, y: 1.5, heading_deg: 0 }
  odometry_error: 0.15
mission:
  goal_landmark: G1
  via: [K1]
  dock_distance: 1.0
