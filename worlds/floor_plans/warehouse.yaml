# A warehouse: two blocks of six racks (1 m deep, 10 m long) with 2 m aisles between them and a
# 3 m cross aisle, a column grid, a loading dock on the east wall and an office corner. Points of
# interest: pick faces in the aisles, the dock, the office door and the charger. A floor plan for
# `sparta landmarks place` (no mission). See worlds/README.md.
name: warehouse
bounds: { min: [0.0, 0.0], max: [30.0, 20.0] }
obstacles:
  - polygon: [[3, 2], [13, 2], [13, 3], [3, 3]]   # rack 1, west block
  - polygon: [[16, 2], [26, 2], [26, 3], [16, 3]]   # rack 1, east block
  - polygon: [[3, 5], [13, 5], [13, 6], [3, 6]]   # rack 2, west block
  - polygon: [[16, 5], [26, 5], [26, 6], [16, 6]]   # rack 2, east block
  - polygon: [[3, 8], [13, 8], [13, 9], [3, 9]]   # rack 3, west block
  - polygon: [[16, 8], [26, 8], [26, 9], [16, 9]]   # rack 3, east block
  - polygon: [[3, 11], [13, 11], [13, 12], [3, 12]]   # rack 4, west block
  - polygon: [[16, 11], [26, 11], [26, 12], [16, 12]]   # rack 4, east block
  - polygon: [[3, 14], [13, 14], [13, 15], [3, 15]]   # rack 5, west block
  - polygon: [[16, 14], [26, 14], [26, 15], [16, 15]]   # rack 5, east block
  - polygon: [[3, 17], [13, 17], [13, 18], [3, 18]]   # rack 6, west block
  - polygon: [[16, 17], [26, 17], [26, 18], [16, 18]]   # rack 6, east block
  - circle: { center: [14.5, 5.5], radius: 0.25 }   # column
  - circle: { center: [14.5, 11.5], radius: 0.25 }   # column
  - circle: { center: [28.0, 4.0], radius: 0.25 }   # column
  - circle: { center: [28.0, 16.0], radius: 0.25 }   # column
  - polygon: [[0, 17.5], [2.5, 17.5], [2.5, 20], [0, 20]]   # office
points_of_interest:
  - { id: pick_a, position: [8.0, 4.5] }
  - { id: pick_b, position: [21.0, 7.5] }
  - { id: pick_c, position: [5.0, 10.5] }
  - { id: pick_d, position: [23.0, 13.5] }
  - { id: pick_e, position: [10.0, 16.5] }
  - { id: dock, position: [29.0, 10.0] }
  - { id: office_door, position: [3.2, 18.5] }
  - { id: charger, position: [1.0, 1.0] }
robot:
  profile: sparta
  start: { x: 1.0, y: 1.0, heading_deg: 0 }
