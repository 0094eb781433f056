# The paper's ranges swept continuously once at 60 deg/s and once at 30 deg/s (the shipped
# paper_joint_errors_plan.yaml sweeps each three times at each speed): two speeds, for the tests
# of joint errors on the graph, in a third of the time.
format: scara_cpa_ros/plan
format_version: 1
units: {angle: deg, length: mm}
joints:
  - {name: joint1, type: revolute}
  - {name: joint2, type: revolute}
sweeps:
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 30}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 30}
