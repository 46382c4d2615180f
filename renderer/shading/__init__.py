"""Chapters 2-3: the illumination model, specular functions (B*), normals along a span (V*), intensity surfaces (S*), structure-adaptive shading (SA) and their span kernels."""
