format: scara_cpa_ros/calibration
format_version: 1
model: vector
joint_types: [revolute, revolute]
frames: {tracker: laser_tracker, base: scara_base}
parameters:
  a1: {value: 0.3250696579153754, unit: m, std: 3.0974688580418416e-06}
  dtheta1: {value: 0.0, unit: rad, std: 0.0}
  I2: {value: 0.00015339789468890713, unit: '1', std: 1.9530331702543157e-05}
  J2: {value: -0.00012737880849501547, unit: '1', std: 1.6061510781129216e-05}
  a2: {value: 0.27428629389631437, unit: m, std: 2.060131176040291e-06}
  dtheta2: {value: 0.0005057297780287549, unit: rad, std: 1.4998949687208481e-05}
  d2: {value: 4.8107160744601364e-05, unit: m, std: 8.13015767237456e-06}
base_in_tracker:
- [-0.3829865991475307, 0.9237075018610648, 0.009258287044575089, -0.29539531854430545]
- [-0.9237537967723757, -0.38297202316425166, -0.003369335557704605, 2.0445910289785196]
- [0.0004333843895573241, -0.009842788175666872, 0.9999514646716108, -0.41370642759448917]
- [0.0, 0.0, 0.0, 1.0]
base_in_tracker_std:
  rotation_rad: [7.288272965953477e-06, 1.6158858057680254e-05, 9.528630867254684e-06]
  translation_m: [2.4758867241729074e-06, 2.475886724065489e-06, 0.0]
residuals:
  overall: {mean: 1.0850783239068175e-05, max: 2.8268060578247355e-05, rms: 1.1935640834466111e-05, count: 56}
  per_sweep:
    '1': {mean: 1.1943668041609517e-05, max: 2.109532393496988e-05, rms: 1.2666816832998878e-05, count: 26}
    '2': {mean: 9.903616410199013e-06, max: 2.8268060578247355e-05, rms: 1.1263626966990783e-05, count: 30}
joints:
  '1': {flatness: 2.234266656433072e-05, roundness: 2.6349539515524434e-05, straightness: null}
  '2': {flatness: 2.5620393742713932e-05, roundness: 2.5991820279069877e-05, straightness: null}
fit: {points: 56, sigma: 7.128364995643434e-06, condition_number: 21.798875753746245}
notes: ['cpa, then least squares over all points of every parameter but the two gauge freedoms: dtheta1 = 0 (x1 is x1'' at
    q1 = 0) and O1 held in the plane of the joint-1 circle; d2 and dtheta2 are the least-squares values.', 'std: from the
    Jacobian and the residual variance at the solution.']
source: live campaign
quarantined: []
