%YAML:1.0
---
fraÿe_0: !!opencv-matrix
   rows: 4
   cols: 3
   dt: f
   data: [ 10.5, 20.5, 30.5, 20.5, 10.5, 40.5, 30.5, 40.5 ]
frame_7: !!opencv-matrix
   rows: 1
   cols:àÈ
   dt: d
   data: [ 10.5, 20.5, 30.5, 20.5, 10.5, 40.5, 30.5, 40.5 ]
