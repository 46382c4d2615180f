"""Untimed analyses: error tables, operation counts, stability, Mach bands, the error budget."""
