"""Chapter 5: pixel models and the 2-D primitives (lines, circles, second-order curves, edges of 3-D objects)."""
