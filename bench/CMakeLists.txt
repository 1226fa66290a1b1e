# Benchmarks: make bench runs every bin/bench_* through scripts/bench.
# bench_code: `codedvo code --dataset` end to end (read, code, write) on rendered, worst-case
# and synthetic frames, with CodedVO's Python generator measured in the same run (a script, see
# bench/bench_code.py.in; it needs the codedvo CLI and random_depth_rgbd).
add_executable(random_depth_rgbd random_depth_rgbd.cc)
target_link_libraries(random_depth_rgbd PRIVATE codedvo_core)
codedvo_warnings(random_depth_rgbd)
configure_file(bench_code.py.in ${CMAKE_BINARY_DIR}/bin/bench_code @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
  WORLD_EXECUTE)
add_custom_target(bench_code DEPENDS codedvo random_depth_rgbd)
# bench_depthnet: codedvo predict and codedvo train (depth net, libtorch module) vs the released
# U_Net under python3-torch (inference s/frame, training step, peak memory; a script, see
# bench_depthnet.py.in and codedvo_unet_peer.py).
configure_file(bench_depthnet.py.in ${CMAKE_BINARY_DIR}/bin/bench_depthnet @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
  WORLD_EXECUTE)
# bench_denoise: render --denoise at 8 spp vs 64 spp (error, texture detail, cost, ORB-SLAM2 ATE;
# a script, see bench_denoise.py.in).
configure_file(bench_denoise.py.in ${CMAKE_BINARY_DIR}/bin/bench_denoise @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
  WORLD_EXECUTE)
# bench_fidelity: codedvo render --material-model blender vs Blender Cycles with matched settings
# (mean-radiance ratios, noise-free RMSE, depth agreement; a script, see bench_fidelity.py.in).
configure_file(bench_fidelity.py.in ${CMAKE_BINARY_DIR}/bin/bench_fidelity @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
  WORLD_EXECUTE)
# bench_odometry: codedvo odometry (our backends, 1 and 2 threads) vs the ORB-SLAM2 and Open3D
# peers on rendered diningroom and corridor sequences, AiF and coded RGB with gt depth (ATE, RPE,
# tracked fraction, fps; a script, see bench_odometry.py.in and open3d_odometry.py).
configure_file(bench_odometry.py.in ${CMAKE_BINARY_DIR}/bin/bench_odometry @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
  WORLD_EXECUTE)
# bench_render: codedvo render vs Blender Cycles (renderer; a script, see bench/bench_render.sh.in).
configure_file(bench_render.sh.in ${CMAKE_BINARY_DIR}/bin/bench_render @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
  WORLD_EXECUTE)
