<?xml version="1.0"?>
<opencv_storage>
<image_width>640</image_width>
<image_height>480</image_height>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    6.1225000000000000e+02 0. 3.1812500000000000e+02 0.
    6.1150000000000000e+02 2.4275000000000000e+02 0. 0. 1.</data></camera_matrix>
<distortion_coefficients type_id="opencv-matrix">
  <rows>1</rows>
  <cols>8</cols>
  <dt>d</dt>
  <data>
    -0.2 0.05 0.001 -0.0004 0. 0. 0. 0.</data></distortion_coefficients>
</opencv_storage>
