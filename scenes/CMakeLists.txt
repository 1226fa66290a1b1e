# scenes: the renderer's scene representation, the glTF loader/writer and the built-in
# procedural indoor scenes. Uses core only.
codedvo_library(codedvo_scenes
  SOURCES scene.cc gltf_loader.cc gltf_writer.cc builtin_scenes.cc
  DEPS codedvo_core
  PRIVATE_DEPS TinyGLTF::TinyGLTF meshoptimizer::meshoptimizer PkgConfig::OIIO Eigen3::Eigen
    nlohmann_json::nlohmann_json)
