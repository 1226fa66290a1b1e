# optics: PSF banks of phase masks (Fourier optics) and coded-image simulation. Uses core only.
codedvo_library(codedvo_optics
  SOURCES psf_bank.cc
  DEPS codedvo_core
  PRIVATE_DEPS PkgConfig::FFTW3F)
