thirdeye_rig: 1
cameras:
  [left, right]: {width: 8}
