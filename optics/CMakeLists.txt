# optics: PSF banks of phase masks (Fourier optics) and coded-image simulation. Uses core only.
codedvo_library(codedvo_optics
  SOURCES psf_bank.cc optics_options.cc phase_mask.cc zernike.cc psf.cc psf_bank_io.cc
    coded_image.cc coded_image_direct.cc coded_frame.cc fftw_wrappers.cc layer_scene.cc
    sensor_noise.cc batch_coder.cc bank_source.cc psf_resample.cc
  DEPS codedvo_core
  PRIVATE_DEPS PkgConfig::FFTW3F PkgConfig::FFTW3 PkgConfig::OIIO)
