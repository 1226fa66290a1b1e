# optics: PSF banks of phase masks (Fourier optics) and coded-image simulation. Uses core only.
codedvo_library(codedvo_optics
  SOURCES psf_bank.cc optics_options.cc phase_mask.cc zernike.cc psf.cc psf_bank_io.cc
  DEPS codedvo_core
  PRIVATE_DEPS PkgConfig::FFTW3F PkgConfig::FFTW3 PkgConfig::OIIO)
