{camera_model: pinhole, intrinsics: &k [458.654, 457.296, 367.215, 248.375], distortion_model: radtan,
 distortion_coefficients: [0, 0, 0, 0], resolution: [752, 480], rate_hz: !!float 20, T_BS: {rows: 4, cols: 4,
 data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}}
