// B1: Schlick's rational approximation of x^n: x / (n - (n - 1) x).
// shadebench: coefficients b1
// sb_c0 = (n, n - 1, 0, 0): renderer/shading/specular.py setup_b1, once per material.
float specular(float x, float n) {
    return x / (sb_c0.x - sb_c0.y * x);
}
