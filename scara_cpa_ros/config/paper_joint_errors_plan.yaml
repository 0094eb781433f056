# The paper's ranges swept continuously six times each, three at 60 deg/s and three at 30 deg/s: two
# speeds, so that each joint's lost motion (the same offset at every speed) is told from the tracker's
# clock offset (a shift that grows with the speed); for identify --joint-errors K.
format: scara_cpa_ros/plan
format_version: 1
units: {angle: deg, length: mm}
joints:
  - {name: joint1, type: revolute}
  - {name: joint2, type: revolute}
sweeps:
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 30}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 30}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 30}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 30}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 30}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 30}
