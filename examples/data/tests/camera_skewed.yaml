# camera_info with a skewed camera_matrix (K[0][1] != 0): comap's pinhole model has no skew
image_width: 640
image_height: 480
camera_matrix:
  rows: 3
  cols: 3
  data: [500, 2, 319.5, 0, 500, 239.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0, 0, 0, 0, 0]
