# The paper's sweeps measured continuously: joint 1 from -15 to 90 deg at q2 = -30 deg, then joint 2
# from -100 to 30 deg at q1 = 50 deg, each out and back at 60 deg/s while the tracker streams (the
# readings of the constant-speed part are used; both ways, so that the clock offset is identified).
# Each range swept 12 times: the readings of a sweep share the rest errors of the joint it holds still,
# which only more sweeps average out (each approached afresh; scara-cpa plan --continuous --sweeps).
format: scara_cpa_ros/plan
format_version: 1
units: {angle: deg, length: mm}
joints:
  - {name: joint1, type: revolute}
  - {name: joint2, type: revolute}
sweeps:
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
