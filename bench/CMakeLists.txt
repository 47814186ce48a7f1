# Google Benchmark programs for the inner loops.
