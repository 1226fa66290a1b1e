# depthnet: the CodedVO U-Net for metric depth from coded images (issue 12). Its own target,
# using only core. The options, the parameter count and the reference losses need no libtorch
# (codedvo_depthnet); the network and the tensor losses do (codedvo_depthnet_torch, built when
# CODEDVO_WITH_TORCH is ON). A program linked with libtorch takes ~0.6 s more to start here,
# so the CLI will load that part only for train and predict.
codedvo_library(codedvo_depthnet
  SOURCES depth_losses.cc training_data.cc unet.cc
  DEPS codedvo_core)
if(CODEDVO_WITH_TORCH)
  codedvo_library(codedvo_depthnet_torch
    SOURCES torch_training.cc torch_unet.cc
    DEPS codedvo_depthnet codedvo_torch)
endif()
