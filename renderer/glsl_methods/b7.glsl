// B7: cosine-quadratic: (zeta x + 1 - zeta)^2 where positive, zeta = 7 n / 16.
// shadebench: coefficients b7
// sb_c0 = (zeta, 1 - zeta, 0, 0): renderer/shading/specular.py setup_b7, once per material.
float specular(float x, float n) {
    float t = sb_c0.x * x + sb_c0.y;
    return t > 0.0 ? t * t : 0.0;
}
