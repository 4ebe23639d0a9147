# Untuned (built after the hybrid plan was tuned, to test it on a layout it was not tuned on):
# a 16 × 10 m office wing. Two rows of desks, a printer nobody mapped, a chair left out and a
# colleague crossing the corridor between the rows. The mission calls at landmark V1 on the east
# wall, then docks at G1 on the south wall, facing north. See worlds/README.md.
name: office_wing
bounds: { min: [0.0, 0.0], max: [16.0, 10.0] }
obstacles:
  - polygon: [[2.5, 6.0], [6.5, 6.0], [6.5, 7.2], [2.5, 7.2]]       # desks, north row (west)
  - polygon: [[8.0, 6.0], [12.0, 6.0], [12.0, 7.2], [8.0, 7.2]]     # desks, north row (east)
  - polygon: [[2.5, 2.0], [6.5, 2.0], [6.5, 3.2], [2.5, 3.2]]       # desks, south row (west)
  - polygon: [[8.0, 2.0], [10.0, 2.0], [10.0, 3.2], [8.0, 3.2]]     # desks, south row (east)
  - circle: { center: [14.0, 5.0], radius: 0.3 }                    # a pillar
unknown_obstacles:
  - polygon: [[12.8, 8.8], [13.6, 8.8], [13.6, 9.4], [12.8, 9.4]]   # a printer on the north wall
  - circle: { center: [9.5, 4.4], radius: 0.3 }                      # a chair left in the corridor
moving_obstacles:
  - circle: { center: [7.25, 8.8], radius: 0.25 }                    # someone crossing between the rows
    waypoints: [[7.25, 8.8], [7.25, 0.8]]
    speed: 0.35
landmarks:
  - { id: V1, position: [15.95, 8.3], normal_deg: 180 }   # east wall, facing west
  - { id: G1, position: [12.0, 0.05], normal_deg: 90 }    # south wall, facing north
points_of_interest:
  - { id: reception, position: [14.95, 8.3] }
  - { id: charger, position: [12.0, 1.05] }
robot:
  profile: sparta
  start: { x: 1.2, y: 8.3, heading_deg: 0 }
  odometry_error: 0.15
mission:
  goal_landmark: G1
  via: [V1]
  dock_distance: 1.0
