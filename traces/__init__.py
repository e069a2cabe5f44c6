"""Proof traces: the format (``trace.schema.json``), reading and writing (:mod:`traces.io`),
and the example traces of the small built-in scenarios (``traces/examples/``)."""
