"""The producer: the Algorithm against an omniscient oracle, its parts, its exact
geometry, the built-in scenarios and example traces, the command line."""
