# depthnet: the CodedVO U-Net for metric depth from coded images (issue 12). Its own targets,
# using only core. codedvo_depthnet has no libtorch: the options, the reference losses, the
# training loop, the run's files and prediction, written against depth_net.h's interface, and
# the loader of the libtorch module. codedvo_depthnet_torch (CODEDVO_WITH_TORCH=ON) implements
# the interface; codedvo_depthnet_module wraps it as the .so that `codedvo train` and
# `codedvo predict` open at run time, so that the CLI does not link libtorch (a program linked
# with it takes ~0.6 s more to start here). The module holds static copies of core and
# codedvo_depthnet: they are built position-independent.
codedvo_library(codedvo_depthnet
  SOURCES depth_losses.cc depth_net.cc depthnet_module.cc prediction.cc training_data.cc
    training_run.cc unet.cc
  DEPS codedvo_core
  PRIVATE_DEPS ${CMAKE_DL_LIBS})
target_compile_definitions(codedvo_depthnet PRIVATE
  CODEDVO_DEPTHNET_MODULE_BUILT=$<BOOL:${CODEDVO_WITH_TORCH}>)
if(CODEDVO_WITH_TORCH)
  set_target_properties(codedvo_core codedvo_depthnet PROPERTIES POSITION_INDEPENDENT_CODE ON)
  # PIC would let every exported function be interposed and so not be inlined; the program's
  # hot paths in core (EXR, PNG, images) keep PIE's code generation.
  target_compile_options(codedvo_core PRIVATE -fno-semantic-interposition)
  codedvo_library(codedvo_depthnet_torch
    SOURCES torch_training.cc torch_unet.cc
    DEPS codedvo_depthnet codedvo_torch)
  set_target_properties(codedvo_depthnet_torch PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_library(codedvo_depthnet_module MODULE torch_module.cc)
  target_link_libraries(codedvo_depthnet_module PRIVATE codedvo_depthnet_torch)
  # Only the three entry points are exported; -Bsymbolic keeps the module's own copies of core
  # from binding to the program's.
  set_target_properties(codedvo_depthnet_module PROPERTIES
    PREFIX "" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/codedvo)
  target_link_options(codedvo_depthnet_module PRIVATE -Wl,-Bsymbolic -Wl,--exclude-libs,ALL)
  codedvo_warnings(codedvo_depthnet_module)
endif()
