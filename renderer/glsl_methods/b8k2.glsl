// B8, k = 2: cos^2(eta gamma), 0 where eta gamma >= pi/2; eta so that it equals cos^n(gamma)
// at cos^n's inflection point: eta = arccos(((n-1)/n)^(n/(2k))) / arctan(1/sqrt(n-1)).
// shadebench: coefficients b8k2
// sb_c0 = (eta, 0, 0, 0): renderer/shading/specular.py setup_b8k2, once per material.
float specular(float x, float n) {
    float a = sb_c0.x * acos(x);
    float v = a < 1.5707963267948966 ? cos(a) : 0.0;
    return v * v;
}
