# The tutorial's rig (docs/tutorial-own-rig.md): three 400x300 cameras with
# lens distortion whose axes are not aligned (the right camera turned by up
# to 0.6 deg, the third by up to 0.8 deg and 10 cm above the pair), seen
# through checkerboard captures; the true rig is written as rig_true.yaml.
# thirdeye render configs/tutorial/calibration.yaml --out out/tutorial/calib
mode: calibration
seed: 5
cameras:
  left:  {width: 400, height: 300, fx: 300, fy: 300.6, cx: 200.7, cy: 148.9,
          distortion_model: opencv5, distortion: [-0.2, 0.05, 0.0006, -0.0004, 0.0]}
  right: {width: 400, height: 300, fx: 299.1, fy: 299.5, cx: 198.2, cy: 151.0,
          distortion_model: opencv5, distortion: [-0.18, 0.045, -0.0003, 0.0005, 0.0],
          position_m: [0.12, 0.001, -0.002], rotation_deg: [0.4, -0.6, 0.25]}
  third: {width: 400, height: 300, fx: 301.0, fy: 301.0, cx: 199.5, cy: 150.2,
          distortion_model: opencv5, distortion: [-0.22, 0.06, 0.0, 0.0, 0.0],
          position_m: [0.06, -0.10, 0.003], rotation_deg: [-0.8, 0.3, -0.2]}
  # left is the rig frame; positions in metres, axes rotated by Rx Ry Rz (degrees)
board: {inner_corners: [9, 6], square_m: 0.04}
captures: 24
distance_m: [0.4, 0.85]
max_tilt_deg: 35
supersample: 2
exposure: 0.7
sensor: {auto_exposure: "off", vignetting: 0.15, white_balance: none}
