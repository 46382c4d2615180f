// B2: the quadratic a x^2 + (1 - a) x through x^n's inflection point q at x_q = q^(1/n):
// a = (x_q - q) / (x_q (1 - x_q)); clamped at 0.
// shadebench: coefficients b2
// sb_c0 = (a, 1 - a, 0, 0): renderer/shading/specular.py setup_b2, once per material.
float specular(float x, float n) {
    return max(x * (sb_c0.x * x + sb_c0.y), 0.0);
}
