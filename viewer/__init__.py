"""The Rerun viewer of proof traces (docs/viewer.md).

:mod:`viewer.record` turns trace records into a Rerun recording (:class:`TraceViewer`,
:func:`save_rrd`); its parts are :mod:`viewer.header` (what the header says, the
``--joints`` and ``--slice`` options), :mod:`viewer.fields` (a record's fields read
tolerantly), :mod:`viewer.run` (the run's state, one copy), :mod:`viewer.events` (one
handler per event type), :mod:`viewer.draw` (the frame and the drawing primitives),
:mod:`viewer.static` (the static scene), :mod:`viewer.slice_view` (the slice drawn),
:mod:`viewer.marks` (a verifier report's marks) and :mod:`viewer.layout` (the
blueprint).  :mod:`viewer.sinks` sends a recording to a file, a native viewer, a web
viewer or a headless renderer, :mod:`viewer.style` holds the colours, sizes and draw
order, :mod:`viewer.truth` rebuilds the ground truth (true obstacles, the arm) from a
trace header with the verifier's parser and world model, :mod:`viewer.slices` gives
the slice's planes and :mod:`viewer.spatial` a URDF arm's 3-D scene.

A floor above the contract: it reads traces through :mod:`traces` and may use the
verifier as a library, but imports nothing of the producer (``reference``), the
command line (``graspcert``) or ``scenarios`` (an import-linter contract).
"""
