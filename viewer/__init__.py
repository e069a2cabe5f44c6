"""The Rerun viewer of proof traces (docs/viewer.md).

:mod:`graspcert.viewer.record` turns trace records into a Rerun recording (:class:`TraceViewer`,
:func:`save_rrd`); its parts are :mod:`graspcert.viewer.header` (what the header says, the
``--joints`` and ``--slice`` options), :mod:`graspcert.viewer.fields` (a record's fields read
tolerantly), :mod:`graspcert.viewer.run` (the run's state, one copy), :mod:`graspcert.viewer.events`
(one handler per event type), :mod:`graspcert.viewer.draw` (the frame and the drawing primitives),
:mod:`graspcert.viewer.static` (the static scene), :mod:`graspcert.viewer.slice_view` (the slice
drawn), :mod:`graspcert.viewer.marks` (a verifier report's marks) and :mod:`graspcert.viewer.layout`
(the blueprint).  :mod:`graspcert.viewer.sinks` sends a recording to a file, a native viewer, a web
viewer or a headless renderer, :mod:`graspcert.viewer.style` holds the colours, sizes and draw
order, :mod:`graspcert.viewer.truth` rebuilds the ground truth (true obstacles, the arm) from a
trace header with the verifier's parser and world model, :mod:`graspcert.viewer.slices` gives the
slice's planes and :mod:`graspcert.viewer.spatial` a URDF arm's 3-D scene.

A floor above the contract: it reads traces through :mod:`graspcert.traces` and may use the
verifier as a library, but imports nothing of the producer (``reference``), the
command line (``graspcert``) or ``scenarios`` (an import-linter contract).
"""
