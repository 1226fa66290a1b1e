# renderer: Embree path tracer, handheld trajectories and sequence folders. Uses core and scenes.
codedvo_library(codedvo_renderer
  SOURCES camera.cc ray_caster.cc sky_guide.cc path_tracer.cc lights.cc integrator.cc denoiser.cc ggx_albedo.cc compact_texture.cc handheld_trajectory.cc sequence_writer.cc
    trajectory_source.cc depth_statistics.cc
  DEPS codedvo_core codedvo_scenes Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS embree)
# sqrt and friends need not set errno (nothing reads it), so they compile to single instructions;
# results are unchanged (IEEE sqrt is correctly rounded either way).
target_compile_options(codedvo_renderer PRIVATE -fno-math-errno)
