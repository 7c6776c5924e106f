sensor_type: camera
comment: "cam0 \"TUM-VI\""
T_BS:
  cols: 4
  rows: 4
  data: [1, 0, 0, 0.1,
         0, 1, 0, 0,
         0, 0, 1, 0,
         0, 0, 0, 1]
rate_hz: 20
resolution: [512, 512]
camera_model: pinhole
intrinsics: [190.97847715128717, 190.9733070521226, 254.93170605935475, 256.8974428996504]
distortion_model: equidistant
distortion_coefficients: [0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202, 0.00020293673591811182]
