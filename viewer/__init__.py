"""The Rerun viewer of proof traces (docs/viewer.md).

:mod:`viewer.record` turns trace records into a Rerun recording, :mod:`viewer.sinks`
sends it to a file, a native viewer, a web viewer or a headless renderer,
:mod:`viewer.style` holds the colours, sizes and draw order, and :mod:`viewer.truth`
rebuilds the ground truth (true obstacles, the arm) from a trace header with the
verifier's parser and world model.

A floor above the contract: it reads traces through :mod:`traces` and may use the
verifier as a library, but imports nothing of the producer (``reference``), the
command line (``graspcert``) or ``scenarios`` (an import-linter contract).
"""
