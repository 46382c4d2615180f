// B3: a cubic in u = x - 1, f = 1 + p1 u + p2 u^2 + p3 u^3 (value 1 at 1, value Q = 1/2 and the slope of x^n at x_Q = Q^(1/n), 0 at 0),
// 0 below its cut-off x_c (the largest root or stationary point under x_Q), clamped to [0, 1].
// shadebench: coefficients b3
// sb_c0 = (p1, p2, p3, x_c): renderer/shading/specular.py setup_b3, once per material.
float specular(float x, float n) {
    if (x < sb_c0.w) return 0.0;
    float u = x - 1.0;
    float cub = 1.0 + u * (sb_c0.x + u * (sb_c0.y + u * sb_c0.z));
    return clamp(cub, 0.0, 1.0);
}
