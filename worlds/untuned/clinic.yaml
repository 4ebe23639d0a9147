# Untuned (built after every fix the other worlds showed, and run once as it stands): an 18 × 8 m
# clinic ward. A reception counter, two bed bays on the south wall, a cabinet on the north wall, a
# pillar; a wheelchair, a drip stand and a box nobody mapped; a nurse walking the length of the
# ward and a visitor pacing across its east end. The mission calls at landmark C1 on the east
# side of the first bed bay, then docks at G1 on the east wall, facing west. See worlds/README.md.
name: clinic
bounds: { min: [0.0, 0.0], max: [18.0, 8.0] }
obstacles:
  - polygon: [[2.0, 5.5], [5.0, 5.5], [5.0, 6.3], [2.0, 6.3]]       # reception counter
  - polygon: [[7.0, 0.0], [9.0, 0.0], [9.0, 2.2], [7.0, 2.2]]       # bed bay 1
  - polygon: [[11.0, 0.0], [13.0, 0.0], [13.0, 2.2], [11.0, 2.2]]   # bed bay 2
  - polygon: [[9.0, 7.4], [12.0, 7.4], [12.0, 8.0], [9.0, 8.0]]     # a cabinet on the north wall
  - circle: { center: [15.0, 5.2], radius: 0.3 }                    # a pillar
unknown_obstacles:
  - polygon: [[5.8, 2.2], [6.5, 2.2], [6.5, 2.9], [5.8, 2.9]]       # a wheelchair
  - circle: { center: [12.0, 3.4], radius: 0.15 }                    # a drip stand
  - polygon: [[16.2, 6.5], [16.9, 6.5], [16.9, 7.2], [16.2, 7.2]]   # a box
moving_obstacles:
  - circle: { center: [1.5, 4.0], radius: 0.25 }                     # a nurse walking the ward
    waypoints: [[1.5, 4.0], [16.5, 4.0]]
    speed: 0.45
  - circle: { center: [14.0, 2.5], radius: 0.25 }                    # a visitor pacing
    waypoints: [[14.0, 2.5], [14.0, 6.8]]
    speed: 0.3
landmarks:
  - { id: C1, position: [9.05, 1.1], normal_deg: 0 }      # east side of bed bay 1, facing east
  - { id: G1, position: [17.95, 3.0], normal_deg: 180 }   # east wall, facing west
points_of_interest:
  - { id: bay_1, position: [10.05, 1.1] }
  - { id: nurses_station, position: [16.95, 3.0] }
robot:
  profile: sparta
  start: { x: 1.0, y: 7.0, heading_deg: 0 }
  odometry_error: 0.15
mission:
  goal_landmark: G1
  via: [C1]
  dock_distance: 1.0
