# evaluator: trajectory errors (ATE / RPE as evo), depth-map metrics, dataset readers, result
# tables and figures. Uses only core; OpenCV (imgproc) stays inside plot .cc files.
codedvo_library(codedvo_evaluator
  SOURCES
    alignment.cc association.cc depth_eval.cc depth_metrics.cc trajectory_metrics.cc
  DEPS codedvo_core Eigen3::Eigen)
