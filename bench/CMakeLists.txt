# bench/ — benchmarks (Google Benchmark); not tests.
