# evaluator: trajectory errors (ATE / RPE as evo), depth-map metrics, dataset readers, result
# tables and figures. Uses only core; OpenCV (imgproc) stays inside plots.cc.
codedvo_library(codedvo_evaluator
  SOURCES
    alignment.cc association.cc datasets.cc depth_bins.cc depth_eval.cc depth_metrics.cc plots.cc
    result_table.cc
    trajectory_metrics.cc
  DEPS codedvo_core Eigen3::Eigen
  PRIVATE_DEPS codedvo_opencv)
add_subdirectory(depthnet)
