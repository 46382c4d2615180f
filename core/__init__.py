"""The shared bottom layer: scene specs and the corpus, geometry, image I/O and caches.
Nothing here imports another shadebench package."""
