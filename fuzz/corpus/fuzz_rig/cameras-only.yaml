thirdeye_rig: 1
cameras:
  left:
    width: 640
    height: 480
    fx: 40.5
    fy: 40.5
    cx: 319.5
    cy: 239.5
    distortion_model: opencv5
    distortion: [-0.1, 0.01, 0.001, -0.002, 0]
    cam_from_rig: {R: [1, 0, 0, 0, 1, 0, 0, 0, 1], t: [0, 0, 0]}
    rms_px: 0.2
    stddev: [0.5, 0.5, 0.3, 0.3]
  right:
    width: 640
    height: 480
    fx: 40
    cx: 320.0
    cy: 240.0
    distortion_model: rational8
    distortion: [0, 0, 0, 0, 0, 0, 0, 0]
    cam_from_rig: {R: [0.99500416527802582, 0, 0.099833416646828155, 0, 1, 0, -0.099833416646828155, 0, 0.99500416527802582], t: [-0.1, 0, 0]}
  third:
    width: 640
    height: 480
    fx: 40
    cx: 320.0
    cy: 240.0
