# Untuned (built at the end of the hybrid plan's tuning, and not tuned on): a 14 × 10 m
# workshop. A lathe and a mill on the north side, a workbench against the south wall, a column;
# a pallet and a toolbox nobody mapped; someone walking across the shop and a cart pushed up and
# down beside the east bay. The mission calls at landmark W1 on the north wall, then docks at G2
# on the east wall, facing west. See worlds/README.md.
name: workshop
bounds: { min: [0.0, 0.0], max: [14.0, 10.0] }
obstacles:
  - polygon: [[3.0, 6.5], [5.0, 6.5], [5.0, 7.5], [3.0, 7.5]]       # lathe
  - polygon: [[8.0, 6.5], [10.0, 6.5], [10.0, 7.5], [8.0, 7.5]]     # mill
  - polygon: [[4.0, 0.0], [8.0, 0.0], [8.0, 0.8], [4.0, 0.8]]       # workbench on the south wall
  - circle: { center: [7.0, 4.0], radius: 0.25 }                    # a column
unknown_obstacles:
  - polygon: [[9.0, 2.8], [9.8, 2.8], [9.8, 3.6], [9.0, 3.6]]       # a pallet
  - circle: { center: [2.5, 3.0], radius: 0.25 }                     # a toolbox
moving_obstacles:
  - circle: { center: [1.0, 5.2], radius: 0.25 }                     # someone walking across the shop
    waypoints: [[1.0, 5.2], [12.5, 5.2]]
    speed: 0.4
  - polygon: [[10.7, 1.2], [11.3, 1.2], [11.3, 2.0], [10.7, 2.0]]   # a cart beside the east bay
    waypoints: [[11.0, 1.6], [11.0, 8.5]]
    speed: 0.25
landmarks:
  - { id: W1, position: [6.5, 9.95], normal_deg: 270 }    # north wall, facing south
  - { id: G2, position: [13.95, 2.5], normal_deg: 180 }   # east wall, facing west
points_of_interest:
  - { id: tool_crib, position: [6.5, 8.95] }
  - { id: charger, position: [12.95, 2.5] }
robot:
  profile: sparta
  start: { x: 1.2, y: 1.5, heading_deg: 0 }
  odometry_error: 0.15
mission:
  goal_landmark: G2
  via: [W1]
  dock_distance: 1.0
