// Phong's specular term (thesis B0) as a GLSL method file: the form
// float specular(float x, float n), x = cos(gamma) of the scene's model (V.R or N.H).
float specular(float x, float n) {
    return pow(x, n);
}
