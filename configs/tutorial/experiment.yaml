# The tutorial's experiment (docs/tutorial-own-rig.md): the same raw scene
# captures rectified once with the rig thirdeye calibrate estimated and once
# with the true rig, scored side by side. Paths are relative to this file:
# run from the repository root after the tutorial's earlier steps.
# thirdeye run configs/tutorial/experiment.yaml --out out/tutorial/run
thirdeye_experiment: 1
name: tutorial-own-rig
description: >-
  Raw daylight captures of a three-camera rig with lens distortion and misaligned axes,
  rectified with the calibrated rig (thirdeye calibrate on rendered checkerboard captures)
  and with the true rig.
seed: 1
cases:
  - name: calibrated
    source: triplet_dir
    path: ../../out/tutorial/rectified
  - name: true-rig
    source: triplet_dir
    path: ../../out/tutorial/rectified-true
matchers: [sad, ssd, ncc, shd, elas, encc]
evaluation:
  # N(t) re-evaluated with 16 rigs drawn from the calibrated rig's third-camera
  # covariance (the true rig has none, so its case gets no such column).
  calibration_spread: {samples: 16, seed: 1}
outputs:
  disparities: false
  example_frames: 1
  plots: true
