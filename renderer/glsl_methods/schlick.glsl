// Schlick's rational approximation of x^n (1994): x / (n - n x + x).
float specular(float x, float n) {
    return x / (n - n * x + x);
}
