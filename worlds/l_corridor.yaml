# An L-shaped corridor, 2.4 m wide: the first leg runs east along the south wall, the second
# north along the east side. Landmark L1 at the corner is a via point, L2 at the far end of the
# second leg is the goal. See worlds/README.md.
name: l_corridor
bounds: { min: [0.0, 0.0], max: [14.0, 12.0] }
obstacles:
  - polygon: [[0.0, 2.4], [9.6, 2.4], [9.6, 12.0], [0.0, 12.0]]     # inner wall block (inside of the L)
  - polygon: [[12.0, 0.0], [14.0, 0.0], [14.0, 12.0], [12.0, 12.0]] # outer wall block (east of leg 2)
  - polygon: [[9.6, 8.0], [9.9, 8.0], [9.9, 8.8], [9.6, 8.8]]       # a fire-hose cabinet on the inner wall
unknown_obstacles:
  - polygon: [[5.0, 0.0], [5.6, 0.0], [5.6, 0.4], [5.0, 0.4]]       # a box left against the south wall
  - circle: { center: [11.6, 6.0], radius: 0.3 }                     # a bin against the outer wall
moving_obstacles:
  - circle: { center: [10.4, 10.0], radius: 0.25 }                   # someone walking the second leg
    waypoints: [[10.4, 10.0], [10.4, 3.5]]
    speed: 0.3
landmarks:
  - { id: L1, position: [11.95, 1.2], normal_deg: 180 }   # the corner: outer wall at the end of leg 1
  - { id: L2, position: [10.8, 11.95], normal_deg: 270 }  # the end of leg 2: north wall, facing south
points_of_interest:
  - { id: corner, position: [10.95, 1.2] }
  - { id: end, position: [10.8, 10.95] }
robot:
  profile: sparta
  start: { x: 1.0, y: 1.2, heading_deg: 0 }
mission:
  goal_landmark: L2
  via: [L1]
  dock_distance: 1.0
