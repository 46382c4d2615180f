// B0 with pow written out as llvmpipe compiles it: exp2(n log2 x).
float specular(float x, float n) {
    return exp2(n * log2(x));
}
