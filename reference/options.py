"""The run options' choices (docs/scenarios.md, ``[options]``), in a module of their
own so that the command line can offer them without loading the Algorithm."""

from __future__ import annotations

MEMORY_MODES = ("persistent", "per-call")  # options.memory
TARGET_ORDERS = ("first", "nearest")  # options.target_order
PLANNERS = ("adaptive", "astar")  # options.planner: PI's search
