# core: errors, images and their files, deep layer files, strict JSON options, atomic writes,
# threads, progress, run records. Every module may use it; it uses no other module.
codedvo_library(codedvo_core
  SOURCES
    atomic_file.cc deep_layers.cc depth_io.cc depth_layers.cc enum_names.cc error.cc image.cc
    exr_float_reader.cc exr_header.cc exr_scanline.cc image_io.cc json_fields.cc limits.cc npy.cc oiio_exr_input.cc
    option_table.cc parallel.cc png_codec.cc progress.cc rgbd_frames.cc run_record.cc sequence_folder.cc srgb.cc
    statistics.cc synthetic_rgbd.cc trajectory.cc tum_index.cc
  DEPS nlohmann_json::nlohmann_json Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS PkgConfig::OIIO OpenEXR::OpenEXR PNG::PNG PkgConfig::DEFLATE)
target_compile_definitions(codedvo_core PRIVATE CODEDVO_VERSION="${PROJECT_VERSION}")
