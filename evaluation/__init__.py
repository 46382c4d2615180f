"""Scene corpus, metrics, registries, runner and command line of shadebench."""
