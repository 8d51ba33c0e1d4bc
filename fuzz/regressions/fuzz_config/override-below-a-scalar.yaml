rig: KKK\\\\\\\\\\\\\KKKKKKKKKKKKKKK}
sequence:
  path:
    - {posÿÿÿÿÿÿÿÿition: [0, 1, 2], yaw_deg:cam_frosition: [0, 7, 2], yaw_deg: 5}

#@@
rig.width=40
sequence.path.0.yth.0.yaw_deg=3
new.key=[1, 2]
