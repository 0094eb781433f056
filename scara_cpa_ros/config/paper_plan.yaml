# The paper's campaign (Chanal et al. 2021, Appendix A): joint 1 from -15 to 90 deg by 5 at
# q2 = -30 deg, then joint 2 from -100 to 30 deg by 5 at q1 = 50 deg (its -30 deg pose is one of
# joint 1's), and the eight poses Appendix A lists twice, the target re-seated between the two.
format: scara_cpa_ros/plan
format_version: 1
units: {angle: deg, length: mm}
joints:
  - {name: joint1, type: revolute}
  - {name: joint2, type: revolute}
sweeps:
  - joint: 1
    home: [0, -30]
    from: -15
    to: 90
    step: 5
    repeat: [-10, 0, 20, 65]
  - joint: 2
    home: [50, 0]
    from: -100
    to: 30
    step: 5
    skip: [-30]
    repeat: [-75, -50, -20, 5]
