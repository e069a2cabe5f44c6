"""Campaigns: many runs of the Algorithm, each verified, summarised and plotted
(docs/campaigns.md).

``graspcert campaign SPEC.toml -o DIR`` expands a spec (scenarios, random scenes from
families, a grid of scenario keys) into runs; each run is made by the reference (or
another implementation, ``[producer]``), its trace is checked by the independent
verifier, and one row per run goes to ``DIR/results.csv``.  docs/campaigns.md is the
user's account.  This package sits below the command line: it imports the producer,
the verifier, the trace contract and the built-in scenarios themselves, never
``graspcert.cli``, ``graspcert.api`` or the package root's lazy API (an import contract,
pyproject.toml); none of those floors imports it.

* :mod:`.spec`: the spec file, read and checked;
* :mod:`.scenes` (and :mod:`.chains`, its URDF chains): the repository's one random-scene
  generator, behind the families, the honest sweep and the tests' random scenarios;
* :mod:`.families`: random scenes, deterministic from (family, seed, index); their
  parameters in :mod:`.params`;
* :mod:`.baselines`: the omniscient shortest path and the physical breadth-first
  exploration the paper argues against;
* :mod:`.worker`: one run (produce, verify, count) in a worker process; :mod:`.text`
  cuts its failure reasons at a word;
* :mod:`.driver`: the run list, the pool or Dask cluster, ``--resume``, the progress bar,
  results.csv / results.jsonl;
* :mod:`.report`: summary.md (:mod:`.report.summary`) and the plots
  (:mod:`.report.plots`) from the rows (:mod:`.report.rows`).
"""
