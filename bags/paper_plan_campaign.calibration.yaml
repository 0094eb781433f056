format: scara_cpa_ros/calibration
format_version: 1
model: vector
joint_types: [revolute, revolute]
frames: {tracker: laser_tracker, base: scara_base}
parameters:
  a1: {value: 0.32506897514069816, unit: m, std: 3.1401656052902406e-06}
  dtheta1: {value: 0.0, unit: rad, std: 0.0}
  I2: {value: 0.00015339749689193837, unit: '1', std: 1.979952129993402e-05}
  J2: {value: -0.00012737867337634143, unit: '1', std: 1.6282941232097133e-05}
  a2: {value: 0.27428643163306743, unit: m, std: 2.0885288465923596e-06}
  dtheta2: {value: 0.0005031739043191314, unit: rad, std: 1.5205713071752415e-05}
  d2: {value: 4.810706816922279e-05, unit: m, std: 8.242220980814896e-06}
base_in_tracker:
- [-0.38298574448723105, 0.9237078562189315, 0.009258287043894906, -0.295395293679598]
- [-0.9237541511166533, -0.382971168463299, -0.003369335336058539, 2.044590283247873]
- [0.00043337548701572956, -0.00984278849113496, 0.999951464672364, -0.4137064304125439]
- [0.0, 0.0, 0.0, 1.0]
base_in_tracker_std:
  rotation_rad: [7.3887338243775835e-06, 1.638162460796698e-05, 9.659997609323023e-06]
  translation_m: [2.510015335171212e-06, 2.510015335108643e-06, 0.0]
residuals:
  overall: {mean: 1.0981673588475964e-05, max: 2.8664161028332526e-05, rms: 1.2100166472467792e-05, count: 56}
  per_sweep:
    '1': {mean: 1.2182079327853542e-05, max: 2.1102264236776823e-05, rms: 1.2941245996513648e-05, count: 26}
    '2': {mean: 9.941321947682059e-06, max: 2.8664161028332526e-05, rms: 1.1320797319595753e-05, count: 30}
joints:
  '1': {flatness: 2.2342641012489566e-05, roundness: 2.636505815489798e-05, straightness: null}
  '2': {flatness: 2.562040484727784e-05, roundness: 2.6011375515611057e-05, straightness: null}
fit: {points: 56, sigma: 7.226625224405549e-06, condition_number: 21.79887033645403}
notes: ['cpa, then least squares over all points of every parameter but the two gauge freedoms: dtheta1 = 0 (x1 is x1'' at
    q1 = 0) and O1 held in the plane of the joint-1 circle; d2 and dtheta2 are the least-squares values.', 'std: from the
    Jacobian and the residual variance at the solution.']
source: live campaign
quarantined: []
warnings: []
