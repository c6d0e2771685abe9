%YAML:1.0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5, 0, 3, 0, five, 2, 0, 0, 1 ]
