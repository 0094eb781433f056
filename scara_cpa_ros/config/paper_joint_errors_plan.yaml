# The paper's ranges swept continuously six times each, three at 60 deg/s and three at 30 deg/s: two
# speeds, so that each joint's lost motion (the same offset at every speed) is told from the tracker's
# clock offset (a shift that grows with the speed); for identify --joint-errors K. First, a reversal test
# of each joint (ISO 230-2's reversal value, in steps) at two poses of its sweep: each pose approached from
# 2 deg below, then stops 0.02 to 0.7 deg back from it; the same from 2 deg above; so that the lost motion's
# take-up over the travel after a reversal (take_up<k>, 1-3 mrad on a harmonic drive) is identified too.
format: scara_cpa_ros/plan
format_version: 1
units: {angle: deg, length: mm}
joints:
  - {name: joint1, type: revolute}
  - {name: joint2, type: revolute}
sweeps:
  - joint: 1
    home: [0, -30]
    values: [18, 20, 19.98, 19.96, 19.92, 19.86, 19.76, 19.6, 19.3, 22, 20, 20.02, 20.04, 20.08, 20.14, 20.24, 20.4, 20.7,
             63, 65, 64.98, 64.96, 64.92, 64.86, 64.76, 64.6, 64.3, 67, 65, 65.02, 65.04, 65.08, 65.14, 65.24, 65.4, 65.7]
  - joint: 2
    home: [50, 0]
    values: [-92, -90, -90.02, -90.04, -90.08, -90.14, -90.24, -90.4, -90.7, -88, -90, -89.98, -89.96, -89.92, -89.86,
             -89.76, -89.6, -89.3, -32, -30, -30.02, -30.04, -30.08, -30.14, -30.24, -30.4, -30.7, -28, -30, -29.98,
             -29.96, -29.92, -29.86, -29.76, -29.6, -29.3]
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
