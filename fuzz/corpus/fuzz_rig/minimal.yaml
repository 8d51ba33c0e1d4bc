thirdeye_rig: 1
cameras:
  only: {width: 8, height: 4, fx: 5, cx: 4, cy: 2}
