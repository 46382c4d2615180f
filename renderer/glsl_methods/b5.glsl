// B5: piecewise: B3's cubic from x_Q = 0.5^(1/n) up, the rational x / (alpha - beta x) below,
// alpha = 2 n x_Q, beta = 2 (n - 1).
// shadebench: coefficients b5
// sb_c0 = (p1, p2, p3, x_Q), sb_c1 = (alpha, beta, 0, 0): specular.py setup_b5, per material.
float specular(float x, float n) {
    if (x >= sb_c0.w) {
        float u = x - 1.0;
        float cub = 1.0 + u * (sb_c0.x + u * (sb_c0.y + u * sb_c0.z));
        return clamp(cub, 0.0, 1.0);
    }
    return x / (sb_c1.x - sb_c1.y * x);
}
