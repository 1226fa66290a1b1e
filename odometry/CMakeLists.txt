# odometry: RGB-D visual odometry (unsharp-masked colour + metric depth -> camera-to-world poses).
# Uses only core; OpenCV (core, features2d, rgbd) stays inside the .cc files.
codedvo_library(codedvo_odometry
  SOURCES bundle_adjuster.cc depth_filter.cc frame_reader.cc odometry.cc orb_features.cc
    orb_local_mapping.cc orb_map.cc orb_matcher.cc orb_new_points.cc orb_tracker.cc pose_optimizer.cc unsharp_mask.cc
  DEPS codedvo_core Eigen3::Eigen
  PRIVATE_DEPS codedvo_opencv_rgbd)
# The unsharp mask's colour loops vectorise only when sqrt need not set errno and a select may
# evaluate both sides (a division the scalar code would skip): neither is used in that file.
set_source_files_properties(unsharp_mask.cc PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
