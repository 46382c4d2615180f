"""Chapter 4: perspective-correct interpolation (P1-P3), texture-coordinate kernels (P4, P5), texel sampling, texture x lighting."""
