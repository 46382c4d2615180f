// B0: Phong's specular term, exact: cos^n(gamma) = x^n (GLSL's pow; llvmpipe computes it
// as exp2(n log2 x) in float32). The suite's GLSL Phong, the baseline of every GLSL timing.
//
// Form: float specular(float x, float n), x = cos(gamma) of the scene's model (V.R or N.H),
// called where x > 0, with x clamped to at most 1.
float specular(float x, float n) {
    return pow(x, n);
}
