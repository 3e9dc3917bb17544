image_width: 640
image_height: 480
camera_matrix:
  rows: 3
  data: [500, 0, 319.5, 0, 500, 239.5, 0, 0, 1
distortion_model: plumb_bob
