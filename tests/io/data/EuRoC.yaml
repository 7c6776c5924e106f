%YAML:1.0
# ORB-SLAM2 monocular settings for the EuRoC MAV dataset, cam0 (the layout ORB-SLAM2 ships as
# Examples/Monocular/EuRoC.yaml). Values from EuRoC's cam0/sensor.yaml: pinhole intrinsics and
# radial-tangential distortion (k1 k2 p1 p2), 752x480 at 20 Hz.

# Pinhole intrinsics in pixels.
Camera.fx: 458.654
Camera.fy: 457.296
Camera.cx: 367.215
Camera.cy: 248.375

# Radial-tangential distortion.
Camera.k1: -0.28340811
Camera.k2: 0.07395907
Camera.p1: 0.00019359
Camera.p2: 1.76187114e-05

Camera.width: 752
Camera.height: 480

# Frame rate of the camera.
Camera.fps: 20.0

# Channel order of colour images: 0 BGR, 1 RGB (EuRoC is grey, so unused).
Camera.RGB: 1

# ORB extractor: features per image, pyramid scale factor and levels, FAST thresholds (the first one tried
# in each grid cell, and the lower one used where a cell has no corner at the first).
ORBextractor.nFeatures: 1000
ORBextractor.scaleFactor: 1.2
ORBextractor.nLevels: 8
ORBextractor.iniThFAST: 20
ORBextractor.minThFAST: 7

# Viewer settings (read by ORB-SLAM2's viewer; ignored here).
Viewer.KeyFrameSize: 0.05
Viewer.KeyFrameLineWidth: 1
Viewer.GraphLineWidth: 0.9
Viewer.PointSize: 2
Viewer.CameraSize: 0.08
Viewer.CameraLineWidth: 3
Viewer.ViewpointX: 0
Viewer.ViewpointY: -0.7
Viewer.ViewpointZ: -1.8
Viewer.ViewpointF: 500
