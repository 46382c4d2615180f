// B4: a cubic in u = x - 1, f = 1 + p1 u + p2 u^2 + p3 u^3 (values 1 at 1, Q = 1/2 at Q^(1/n), G = 1/18 at G^(1/n), 0 at 0),
// 0 below its cut-off x_c (the largest root or stationary point under x_Q), clamped to [0, 1].
// shadebench: coefficients b4
// sb_c0 = (p1, p2, p3, x_c): renderer/shading/specular.py setup_b4, once per material.
float specular(float x, float n) {
    if (x < sb_c0.w) return 0.0;
    float u = x - 1.0;
    float cub = 1.0 + u * (sb_c0.x + u * (sb_c0.y + u * sb_c0.z));
    return clamp(cub, 0.0, 1.0);
}
