# A 4-axis SCARA (R-R-P-R) campaign: the paper's two sweeps, then the quill (joint 3) over 150 mm
# and the tool roll (joint 4) over 340 deg, the tool 50 mm off the roll axis.
format: scara_cpa_ros/plan
format_version: 1
units: {angle: deg, length: mm}
joints:
  - {name: joint1, type: revolute}
  - {name: joint2, type: revolute}
  - {name: joint3, type: prismatic}
  - {name: joint4, type: revolute}
sweeps:
  - {joint: 1, home: [50, -30, 50, 0], from: -15, to: 90, step: 5}
  - {joint: 2, home: [50, -30, 50, 0], from: -100, to: 30, step: 5}
  - {joint: 3, home: [50, -30, 50, 0], from: 0, to: 150, step: 10}
  - {joint: 4, home: [50, -30, 50, 0], from: -170, to: 170, step: 10}
