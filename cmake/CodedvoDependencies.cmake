# Finds the Debian packages the project links against, as imported targets.
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET fftw3f)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
# Debian's OpenImageIO CMake config names OpenCV paths and tools that may be absent, so use its
# pkg-config file instead.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(OpenEXR CONFIG REQUIRED)
# libpng (CMake's FindPNG, target PNG::PNG): core decodes PNGs with it directly, with its own
# error handlers (core/png_codec.h).
find_package(PNG REQUIRED)
# libdeflate: inflates the chunks of float EXRs 1.6x faster than zlib (core/exr_float_reader.h).
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
find_package(GTest CONFIG REQUIRED)
# OpenCV: only core + imgproc (drawing, colour maps) for the evaluator's figures, used inside .cc
# files only. Debian's libopencv-imgproc-dev ships neither a CMake config nor a .pc file.
find_path(OPENCV_INCLUDE_DIR opencv2/imgproc.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_CORE_LIBRARY opencv_core REQUIRED)
find_library(OPENCV_IMGPROC_LIBRARY opencv_imgproc REQUIRED)
add_library(codedvo_opencv INTERFACE IMPORTED)
target_include_directories(codedvo_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
target_link_libraries(codedvo_opencv INTERFACE ${OPENCV_IMGPROC_LIBRARY} ${OPENCV_CORE_LIBRARY})
# OpenCV contrib's rgbd module (libopencv-contrib-dev) for the odometry's dense backend.
# features2d (ORB, FAST) for its feature backend.
find_library(OPENCV_RGBD_LIBRARY opencv_rgbd REQUIRED)
find_library(OPENCV_FEATURES2D_LIBRARY opencv_features2d REQUIRED)
add_library(codedvo_opencv_rgbd INTERFACE IMPORTED)
target_link_libraries(codedvo_opencv_rgbd INTERFACE ${OPENCV_RGBD_LIBRARY}
  ${OPENCV_FEATURES2D_LIBRARY} codedvo_opencv)
# Renderer and scenes: tinygltf (glTF loader), meshoptimizer (EXT_meshopt_compression) and
# Embree 3 (ray tracing); Debian ships CMake configs for all three.
find_package(TinyGLTF CONFIG REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
# libtorch (Debian libtorch-dev, PyTorch 1.13's C++ API) for the depth net (evaluator/depthnet):
# CODEDVO_WITH_TORCH=OFF builds and tests everything else without it. Its headers are marked
# SYSTEM (they do not build warning-free under -Wpedantic); a CUDA build of libtorch is found
# the same way through CMAKE_PREFIX_PATH.
option(CODEDVO_WITH_TORCH "Build the depth net with libtorch (libtorch-dev)" ON)
if(CODEDVO_WITH_TORCH)
  find_package(Torch CONFIG REQUIRED)
  add_library(codedvo_torch INTERFACE IMPORTED)
  target_include_directories(codedvo_torch SYSTEM INTERFACE ${TORCH_INCLUDE_DIRS})
  target_link_libraries(codedvo_torch INTERFACE ${TORCH_LIBRARIES})
endif()
