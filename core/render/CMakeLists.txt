# Camera, accumulator, quantization and error estimate, image output.
