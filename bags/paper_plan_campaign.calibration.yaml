format: scara_cpa_ros/calibration
format_version: 1
model: vector
joint_types: [revolute, revolute]
frames: {tracker: laser_tracker, base: scara_base}
parameters:
  a1: {value: 0.32506924180414015, unit: m, std: 3.1364990987983098e-06}
  dtheta1: {value: 0.0, unit: rad, std: 0.0}
  I2: {value: 0.000153397603022145, unit: '1', std: 1.977640365179038e-05}
  J2: {value: -0.0001273788050558544, unit: '1', std: 1.6263925791974725e-05}
  a2: {value: 0.2742864066787974, unit: m, std: 2.0860902476174994e-06}
  dtheta2: {value: 0.0005033482800162322, unit: rad, std: 1.5187952272124503e-05}
  d2: {value: 4.810716104321779e-05, unit: m, std: 8.232599100698262e-06}
base_in_tracker:
- [-0.3829855358709998, 0.9237079427149258, 0.009258287042570191, -0.29539542154902804]
- [-0.9237542376094047, -0.3829709598352026, -0.0033693354792029527, 2.044590541386074]
- [0.0004333731313119569, -0.00984278864261017, 0.999951464671894, -0.41370642834766563]
- [0.0, 0.0, 0.0, 1.0]
base_in_tracker_std:
  rotation_rad: [7.380107364328812e-06, 1.6362488381355902e-05, 9.648710529978276e-06]
  translation_m: [2.507084602014748e-06, 2.5070846019167963e-06, 0.0]
residuals:
  overall: {mean: 1.09759468168833e-05, max: 2.8520137287161716e-05, rms: 1.2086038128767922e-05, count: 56}
  per_sweep:
    '1': {mean: 1.2265548049915692e-05, max: 2.0583564369006595e-05, rms: 1.2995021119435665e-05, count: 26}
    '2': {mean: 9.858292414921894e-06, max: 2.8520137287161716e-05, rms: 1.1238942517192532e-05, count: 30}
joints:
  '1': {flatness: 2.2342641709084664e-05, roundness: 2.6347114837288466e-05, straightness: null}
  '2': {flatness: 2.562039808263063e-05, roundness: 2.599031351108172e-05, straightness: null}
fit: {points: 56, sigma: 7.218187303721328e-06, condition_number: 21.79887295186763}
notes: ['cpa, then least squares over all points of every parameter but the two gauge freedoms: dtheta1 = 0 (x1 is x1'' at
    q1 = 0) and O1 held in the plane of the joint-1 circle; d2 and dtheta2 are the least-squares values.', 'std: from the
    Jacobian and the residual variance at the solution.']
source: live campaign
