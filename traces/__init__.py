"""Proof traces, the contract between producer and checker: the format
(``trace.schema.json``), reading and writing (:mod:`graspcert.traces.io`), and the example traces of
the small built-in scenarios (``traces/examples/``).  Beside the contract, two helpers
its users share: which files may be read or written at all (:mod:`graspcert.traces.files`) and the
interrupt gate that keeps whole records (:mod:`graspcert.traces.signals`).  Imports nothing of the
project, only the standard library."""
