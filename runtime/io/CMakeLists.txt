# runtime/io: dataset readers and writers (EuRoC/ASL, TUM, KITTI, ORB-SLAM2 settings) and the sequence front.
attslam_add_layer(io
  SOURCES
    associate.cc
    euroc.cc
    euroc_writer.cc
    image.cc
    kitti.cc
    sequence.cc
    settings.cc
    text_file.cc
    tum.cc
  LAYERS core
  PRIVATE_LIBS yaml-cpp)
