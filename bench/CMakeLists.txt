# Benchmarks: make bench runs them through scripts/bench.
# bench_code: coded-image simulation (optics), 640x480, 27 layers, 2 threads.
add_executable(bench_code bench_code.cc)
target_link_libraries(bench_code PRIVATE codedvo_optics codedvo_core)
target_compile_definitions(bench_code PRIVATE CODEDVO_SHARED_DIR="${CODEDVO_SHARED_DIR}")
codedvo_warnings(bench_code)
# bench_render: codedvo render vs Blender Cycles (renderer; a script, see bench/bench_render.sh.in).
configure_file(bench_render.sh.in ${CMAKE_BINARY_DIR}/bin/bench_render @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
  WORLD_EXECUTE)
