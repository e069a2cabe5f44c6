"""Proof traces, the contract between producer and checker: the format
(``trace.schema.json``), reading and writing (:mod:`graspcert.traces.io`), and the example traces of
the small built-in scenarios (``traces/examples/``).  Imports nothing of the project,
only the standard library."""
