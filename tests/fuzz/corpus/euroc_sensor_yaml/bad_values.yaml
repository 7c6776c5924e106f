camera_model: pinhole
camera_model: omni
intrinsics: [458.654, 457.296, 367.215]
distortion_model: fov
distortion_coefficients: [.nan, 0x10, 010, 1e400]
resolution: [752.5, 0]
T_BS: {rows: 3, cols: 4, data: [1, 0, 0]}
? [a, b]
: c
