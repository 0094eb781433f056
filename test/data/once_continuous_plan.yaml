# The paper's ranges swept continuously once each (the shipped paper_continuous_plan.yaml sweeps each
# six times): for the tests where that does not matter, in a sixth of the time.
format: scara_cpa_ros/plan
format_version: 1
units: {angle: deg, length: mm}
joints:
  - {name: joint1, type: revolute}
  - {name: joint2, type: revolute}
sweeps:
  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 60}
  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 60}
