format: scara_cpa_ros/calibration
format_version: 1
model: vector
joint_types: [revolute, revolute]
frames: {tracker: laser_tracker, base: scara_base}
parameters:
  a1: {value: 0.3250698102338328, unit: m, std: 3.275270355124743e-06}
  dtheta1: {value: 0.0, unit: rad, std: 0.0}
  I2: {value: 0.00015339888731817777, unit: '1', std: 2.065137607078634e-05}
  J2: {value: -0.00012738041570228164, unit: '1', std: 1.698350657190663e-05}
  a2: {value: 0.2742864702242504, unit: m, std: 2.1783872180119963e-06}
  dtheta2: {value: 0.0005027726923402285, unit: rad, std: 1.5859909666695823e-05}
  d2: {value: 4.8107752567568774e-05, unit: m, std: 8.596845128194606e-06}
base_in_tracker:
- [-0.38298534018393116, 0.9237080238494797, 0.009258287114127484, -0.29539606422393805]
- [-0.9237543187419728, -0.3829707641293201, -0.003369336397326034, 2.044591144228947]
- [0.0004333702253678847, -0.009842789152152432, 0.9999514646681378, -0.41370642000234625]
- [0.0, 0.0, 0.0, 1.0]
base_in_tracker_std:
  rotation_rad: [7.70666165952238e-06, 1.7086397050687906e-05, 1.0075590429666954e-05]
  translation_m: [2.6180080452775486e-06, 2.6180080451901212e-06, 0.0]
residuals:
  overall: {mean: 1.1646793786199435e-05, max: 2.7522938594843894e-05, rms: 1.2620772761873726e-05, count: 56}
  per_sweep:
    '1': {mean: 1.1882307125563938e-05, max: 2.7522938594843894e-05, rms: 1.2871716743480894e-05, count: 26}
    '2': {mean: 1.1442682225416862e-05, max: 2.4923579879527356e-05, rms: 1.2399180478226835e-05, count: 30}
joints:
  '1': {flatness: 2.2342744697097937e-05, roundness: 2.656020410307658e-05, straightness: null}
  '2': {flatness: 2.5621113213976674e-05, roundness: 2.2985018690191428e-05, straightness: null}
fit: {points: 56, sigma: 7.537548760173879e-06, condition_number: 21.79887144851672}
notes: ['cpa, then least squares over all points of every parameter but the two gauge freedoms: dtheta1 = 0 (x1 is x1'' at
    q1 = 0) and O1 held in the plane of the joint-1 circle; d2 and dtheta2 are the least-squares values.', 'std: from the
    Jacobian and the residual variance at the solution.']
source: live campaign
