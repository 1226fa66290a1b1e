# Benchmarks: make bench runs them through scripts/bench.
