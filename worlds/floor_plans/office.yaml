# An office floor: a corridor 1.6 m wide running east–west with five rooms on either side,
# each with a 1 m door and a desk. Points of interest: in every room, 1.6 m in from its door, and
# the lobby at the corridor's west end. A floor plan for `sparta landmarks place` (no mission). See worlds/README.md.
name: office
bounds: { min: [0.0, 0.0], max: [25.0, 16.0] }
obstacles:
  - polygon: [[0, 7.0], [2, 7.0], [2, 7.2], [0, 7.2]]   # corridor wall, south side
  - polygon: [[3, 7.0], [7, 7.0], [7, 7.2], [3, 7.2]]   # corridor wall, south side
  - polygon: [[8, 7.0], [12, 7.0], [12, 7.2], [8, 7.2]]   # corridor wall, south side
  - polygon: [[13, 7.0], [17, 7.0], [17, 7.2], [13, 7.2]]   # corridor wall, south side
  - polygon: [[18, 7.0], [22, 7.0], [22, 7.2], [18, 7.2]]   # corridor wall, south side
  - polygon: [[23, 7.0], [25, 7.0], [25, 7.2], [23, 7.2]]   # corridor wall, south side
  - polygon: [[0, 8.8], [2, 8.8], [2, 9.0], [0, 9.0]]   # corridor wall, north side
  - polygon: [[3, 8.8], [7, 8.8], [7, 9.0], [3, 9.0]]   # corridor wall, north side
  - polygon: [[8, 8.8], [12, 8.8], [12, 9.0], [8, 9.0]]   # corridor wall, north side
  - polygon: [[13, 8.8], [17, 8.8], [17, 9.0], [13, 9.0]]   # corridor wall, north side
  - polygon: [[18, 8.8], [22, 8.8], [22, 9.0], [18, 9.0]]   # corridor wall, north side
  - polygon: [[23, 8.8], [25, 8.8], [25, 9.0], [23, 9.0]]   # corridor wall, north side
  - polygon: [[4.9, 0.0], [5.1, 0.0], [5.1, 7.0], [4.9, 7.0]]   # partition between south rooms
  - polygon: [[4.9, 9.0], [5.1, 9.0], [5.1, 16.0], [4.9, 16.0]]   # partition between north rooms
  - polygon: [[9.9, 0.0], [10.1, 0.0], [10.1, 7.0], [9.9, 7.0]]   # partition between south rooms
  - polygon: [[9.9, 9.0], [10.1, 9.0], [10.1, 16.0], [9.9, 16.0]]   # partition between north rooms
  - polygon: [[14.9, 0.0], [15.1, 0.0], [15.1, 7.0], [14.9, 7.0]]   # partition between south rooms
  - polygon: [[14.9, 9.0], [15.1, 9.0], [15.1, 16.0], [14.9, 16.0]]   # partition between north rooms
  - polygon: [[19.9, 0.0], [20.1, 0.0], [20.1, 7.0], [19.9, 7.0]]   # partition between south rooms
  - polygon: [[19.9, 9.0], [20.1, 9.0], [20.1, 16.0], [19.9, 16.0]]   # partition between north rooms
  - polygon: [[2.2, 2.0], [3.8, 2.0], [3.8, 2.8], [2.2, 2.8]]   # desk, south room 1
  - polygon: [[1.2, 13.2], [2.8, 13.2], [2.8, 14.0], [1.2, 14.0]]   # desk, north room 1
  - polygon: [[7.2, 2.0], [8.8, 2.0], [8.8, 2.8], [7.2, 2.8]]   # desk, south room 2
  - polygon: [[6.2, 13.2], [7.800000000000001, 13.2], [7.800000000000001, 14.0], [6.2, 14.0]]   # desk, north room 2
  - polygon: [[12.2, 2.0], [13.8, 2.0], [13.8, 2.8], [12.2, 2.8]]   # desk, south room 3
  - polygon: [[11.2, 13.2], [12.8, 13.2], [12.8, 14.0], [11.2, 14.0]]   # desk, north room 3
  - polygon: [[17.2, 2.0], [18.8, 2.0], [18.8, 2.8], [17.2, 2.8]]   # desk, south room 4
  - polygon: [[16.2, 13.2], [17.8, 13.2], [17.8, 14.0], [16.2, 14.0]]   # desk, north room 4
  - polygon: [[22.2, 2.0], [23.8, 2.0], [23.8, 2.8], [22.2, 2.8]]   # desk, south room 5
  - polygon: [[21.2, 13.2], [22.8, 13.2], [22.8, 14.0], [21.2, 14.0]]   # desk, north room 5
points_of_interest:
  - { id: lobby, position: [0.8, 8.0] }
  - { id: room_s1, position: [2.5, 5.4] }
  - { id: room_n1, position: [2.5, 10.6] }
  - { id: room_s2, position: [7.5, 5.4] }
  - { id: room_n2, position: [7.5, 10.6] }
  - { id: room_s3, position: [12.5, 5.4] }
  - { id: room_n3, position: [12.5, 10.6] }
  - { id: room_s4, position: [17.5, 5.4] }
  - { id: room_n4, position: [17.5, 10.6] }
  - { id: room_s5, position: [22.5, 5.4] }
  - { id: room_n5, position: [22.5, 10.6] }
robot:
  profile: sparta
  start: { x: 1.0, y: 8.0, heading_deg: 0 }
