# Tests: one GoogleTest binary per module, registered with CTest.
codedvo_test(test_core SOURCES core/npy_test.cc core/image_io_test.cc core/json_fields_test.cc
  core/parallel_test.cc core/synthetic_rgbd_test.cc core/tum_index_test.cc
  core/depth_layers_test.cc core/sequence_folder_test.cc core/option_table_test.cc
  core/deep_layers_test.cc core/enum_names_test.cc core/srgb_test.cc core/limits_test.cc
  core/exr_header_test.cc core/exr_scanline_test.cc core/exr_float_reader_test.cc core/png_codec_test.cc
  core/statistics_test.cc
  core/progress_test.cc
  DEPS codedvo_core OpenEXR::OpenEXR PkgConfig::OIIO)
# PSF banks (optics: masks, Fourier optics, bank files, goldens) and the `codedvo psf` CLI.
codedvo_test(test_psf SOURCES optics/psf_reference_test.cc optics/phase_mask_test.cc
  optics/zernike_test.cc optics/psf_physics_test.cc optics/psf_bank_io_test.cc
  optics/psf_resample_test.cc
  optics/golden_test.cc
  DEPS codedvo_optics PkgConfig::OIIO)
# Coded-image simulation (optics: models, layer assignment, layer stacks, colour, noise).
codedvo_test(test_code SOURCES optics/coded_image_test.cc optics/coded_frame_test.cc
  optics/batch_coder_test.cc
  DEPS codedvo_optics)
# `codedvo code` end to end (runs the CLI).
codedvo_test(test_code_cli SOURCES optics/code_cli_test.cc DEPS codedvo_optics)
add_dependencies(test_code_cli codedvo)
# `codedvo psf` end to end (runs the CLI).
codedvo_test(test_psf_cli SOURCES optics/psf_cli_test.cc DEPS codedvo_optics)
add_dependencies(test_psf_cli codedvo)
# Evaluator: trajectory I/O, association, alignment (evo agreement), RPE, depth metrics, dataset
# readers (ICL-NUIM), result tables.
codedvo_test(test_evaluator SOURCES evaluator/trajectory_io_test.cc evaluator/alignment_test.cc
  evaluator/association_test.cc evaluator/depth_metrics_test.cc evaluator/depth_bins_test.cc evaluator/icl_nuim_test.cc
  evaluator/result_table_test.cc evaluator/options_test.cc DEPS codedvo_evaluator)
# `codedvo eval`, `table` and `plot` end to end (runs the CLI).
codedvo_test(test_evaluator_cli SOURCES evaluator/cli_test.cc DEPS codedvo_evaluator)
# The benchmark pipeline (apps/pipeline/): hashes, stage cache, config, a tiny run; the CLI.
codedvo_test(test_pipeline SOURCES pipeline/pipeline_test.cc DEPS codedvo_pipeline)
codedvo_test(test_pipeline_tables SOURCES pipeline/tables_test.cc DEPS codedvo_pipeline)
codedvo_test(test_bench_cli SOURCES pipeline/bench_cli_test.cc DEPS codedvo_core)
add_dependencies(test_bench_cli codedvo)
# Slurm (issue 13): a real single-node cluster runs scripts/slurm/'s array jobs; the outputs must
# be byte-identical to an unsharded run's. Skipped (exit 77) where Slurm cannot start.
add_test(NAME slurm_array_jobs
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/pipeline/slurm_test.sh $<TARGET_FILE:codedvo>
    ${PROJECT_SOURCE_DIR} ${CODEDVO_SHARED_DIR})
# Label cluster: the sanitizer pass leaves it out (it tests scripts and daemons, not our memory).
set_tests_properties(slurm_array_jobs PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS cluster)
add_dependencies(test_evaluator_cli codedvo)
# Scenes: glTF loader (fixture, shared exports, bad input, meshopt), builtin scenes, export.
codedvo_test(test_scenes SOURCES scenes/scenes_test.cc
  DEPS codedvo_scenes meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json)
# Renderer: analytic checks (furnace, planar depth, projection, coverage, determinism,
# convergence), trajectories, sequence folders and `codedvo render` bad input.
codedvo_test(test_renderer SOURCES renderer/renderer_test.cc renderer/sequence_test.cc renderer/bsdf_test.cc
  renderer/depth_statistics_test.cc renderer/handheld_content_test.cc
  renderer/alpha_test.cc renderer/normal_map_test.cc renderer/options_test.cc renderer/denoiser_test.cc
  renderer/shading_normal_test.cc renderer/environment_light_test.cc renderer/sky_guide_test.cc
  DEPS codedvo_renderer)
add_dependencies(test_renderer codedvo)
# Odometry: both backends on a ray-cast room with known motion, ORB features, the pose
# optimiser, bundle adjustment, the unsharp mask and the depth filter.
codedvo_test(test_odometry SOURCES odometry/odometry_test.cc odometry/orb_features_test.cc
  odometry/pose_optimizer_test.cc odometry/bundle_adjuster_test.cc odometry/orb_map_test.cc
  odometry/prefetch_queue_test.cc odometry/synthetic_room.cc
  DEPS codedvo_odometry codedvo_opencv)
# The room's renderer is the odometry tests' fixture, not code under test: -O2 and no
# instrumentation in every build type, since under the sanitizers it took 90 % of their time.
set_source_files_properties(odometry/synthetic_room.cc PROPERTIES COMPILE_OPTIONS
  "-O2;$<$<BOOL:${CODEDVO_FUZZ}>:-fno-sanitize=all>")

# Depth net (issue 12): options, parameter count and reference losses; with libtorch, the
# network itself and the tensor losses against the reference.
codedvo_test(test_depthnet SOURCES depthnet/depth_losses_test.cc depthnet/training_data_test.cc
  depthnet/training_run_test.cc
  DEPS codedvo_depthnet)
# codedvo train / predict through the binary; without libtorch, their message saying so.
codedvo_test(test_depthnet_cli SOURCES depthnet/cli_test.cc DEPS codedvo_core)
target_compile_definitions(test_depthnet_cli PRIVATE
  CODEDVO_WITH_TORCH=$<BOOL:${CODEDVO_WITH_TORCH}>)
if(CODEDVO_WITH_TORCH)
  # scripts/blur_probe: does a coded net read the code? (issue 13). Skipped without the bank.
  add_test(NAME blur_probe
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/depthnet/blur_probe_test.sh $<TARGET_FILE:codedvo>
      ${PROJECT_SOURCE_DIR} ${CODEDVO_SHARED_DIR})
  set_tests_properties(blur_probe PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  codedvo_test(test_depthnet_torch SOURCES depthnet/torch_unet_test.cc depthnet/torch_training_test.cc
    DEPS codedvo_depthnet_torch)
endif()

# Every bad-input class through the codedvo binary: one line, the prefix, the exit status
# (README "Bad input and exit status").
codedvo_test(test_bad_input SOURCES apps/bad_input_test.cc
  DEPS codedvo_core nlohmann_json::nlohmann_json)
add_dependencies(test_bad_input codedvo)

# Reproducible bytes: renders, batch codes and PSF banks compared byte for byte (runs the CLI).
codedvo_test(test_reproducible SOURCES core/reproducible_test.cc DEPS codedvo_core)
add_dependencies(test_reproducible codedvo)
