%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 6.1225000000000000e+02, 0., 3.1812500000000000e+02, 0.,
       6.1150000000000000e+02, 2.4275000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -2.8100000000000003e-01, 9.1200000000000003e-02,
       1.2300000000000000e-03, -4.4999999999999999e-04,
       -1.0699999999999999e-02 ]
avg_reprojection_error: 2.1000000000000002e-01
