%YAML:1.0
---
frame_0: !!opencv-matrix
   rows: 4
   cols: 2
   dt: f
   data: [ 10.5, 20.5, 30.5, 20.5, 10.5, 40.5, 30.5, 40.5 ]
frame_7: !!opencv-matrix
   rows: 1
   cols: 8
   dt: d
   data: [ 10.5, 20.5, 30.5, 20.5, 10.5, 40.5, 30.5, 40.5 ]
