// B6: logarithmic: 1 - log2(1 - n log2 x) / 2, clamped at 0.
// shadebench: coefficients b6
// sb_c0 = (n, 0, 0, 0): renderer/shading/specular.py setup_b6.
float specular(float x, float n) {
    float u = -sb_c0.x * log2(x);
    return max(1.0 - 0.5 * log2(1.0 + u), 0.0);
}
