# int8 SalNavNet: conv layers at 192x256 (full width and lite x0.25) with GMAC/s and % of the ISA peak, whole frames
# (full and lite at 192x256, the shipped lite model at 96x128) and the non-conv ops, for every variant this CPU has,
# with the scalar reference in the same run and the SIMD / scalar ratio printed at the end.
attslam_add_benchmark(cnn_benchmark cnn_benchmark.cc)
