format: scara_cpa_ros/calibration
format_version: 1
model: vector
joint_types: [revolute, revolute]
frames: {tracker: laser_tracker, base: scara_base}
parameters:
  a1: {value: 0.3250694789611326, unit: m, std: 3.115056207943101e-06}
  dtheta1: {value: 0.0, unit: rad, std: 0.0}
  I2: {value: 0.00015339776203095325, unit: '1', std: 1.9641208315162013e-05}
  J2: {value: -0.00012737863730483554, unit: '1', std: 1.6152711809076763e-05}
  a2: {value: 0.27428646463762374, unit: m, std: 2.0718285488024066e-06}
  dtheta2: {value: 0.000504871634151119, unit: rad, std: 1.5084113054424171e-05}
  d2: {value: 4.8107135863557796e-05, unit: m, std: 8.176317904369288e-06}
base_in_tracker:
- [-0.3829867807593397, 0.9237074265613312, 0.009258287046787704, -0.29539527091297474]
- [-0.9237537214754601, -0.38297220478674454, -0.0033693353970891647, 2.0445910076707063]
- [0.00043338647398961233, -0.009842788030987858, 0.9999514646721316, -0.41370642816788455]
- [0.0, 0.0, 0.0, 1.0]
base_in_tracker_std:
  rotation_rad: [7.329648805883252e-06, 1.6250613273674992e-05, 9.582739468277327e-06]
  translation_m: [2.489944746421369e-06, 2.489944746323749e-06, 0.0]
residuals:
  overall: {mean: 1.0922249866508169e-05, max: 2.860263043308343e-05, rms: 1.2003411101451248e-05, count: 56}
  per_sweep:
    '1': {mean: 1.2070154325013937e-05, max: 2.0296891613615804e-05, rms: 1.276320618397212e-05, count: 26}
    '2': {mean: 9.927399335803167e-06, max: 2.860263043308343e-05, rms: 1.1303686622050383e-05, count: 30}
joints:
  '1': {flatness: 2.2342644747120524e-05, roundness: 2.6370672428166486e-05, straightness: null}
  '2': {flatness: 2.562035996677011e-05, roundness: 2.6024478509023563e-05, straightness: null}
fit: {points: 56, sigma: 7.168839671919487e-06, condition_number: 21.798873538144186}
notes: ['cpa, then least squares over all points of every parameter but the two gauge freedoms: dtheta1 = 0 (x1 is x1'' at
    q1 = 0) and O1 held in the plane of the joint-1 circle; d2 and dtheta2 are the least-squares values.', 'std: from the
    Jacobian and the residual variance at the solution.']
source: live campaign
quarantined: []
warnings: []
