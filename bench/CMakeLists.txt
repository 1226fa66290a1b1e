# Benchmarks: make bench runs them through scripts/bench.
# bench_code: coded-image simulation (optics), 640x480, 27 layers, 2 threads.
add_executable(bench_code bench_code.cc)
target_link_libraries(bench_code PRIVATE codedvo_optics codedvo_core)
target_compile_definitions(bench_code PRIVATE CODEDVO_SHARED_DIR="${CODEDVO_SHARED_DIR}")
codedvo_warnings(bench_code)
