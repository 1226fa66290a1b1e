# Tests: one GoogleTest binary per module, registered with CTest.
codedvo_test(test_core SOURCES core/npy_test.cc core/image_io_test.cc core/json_fields_test.cc
  core/parallel_test.cc core/synthetic_rgbd_test.cc DEPS codedvo_core)
# PSF banks (optics: masks, Fourier optics, bank files, goldens) and the `codedvo psf` CLI.
codedvo_test(test_psf SOURCES optics/psf_reference_test.cc DEPS codedvo_optics)
