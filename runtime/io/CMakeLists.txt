# runtime/io: dataset readers and writers (EuRoC/ASL, TUM, KITTI, ORB-SLAM2 settings) and the sequence front.
target_sources(attslam_runtime PRIVATE
  associate.cc
  euroc.cc
  euroc_writer.cc
  image.cc
  kitti.cc
  sequence.cc
  settings.cc
  text_file.cc
  tum.cc
)
