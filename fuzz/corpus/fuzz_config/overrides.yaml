rig: {width: 400, height: 300}
sequence:
  path:
    - {position: [0, 1, 2], yaw_deg: 0}
    - {position: [0, 7, 2], yaw_deg: 5}

#@@
rig.width=40
sequence.path.1.yaw_deg=3
new.key=[1, 2]
