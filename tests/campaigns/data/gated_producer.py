"""An honest external producer that holds runs back behind a gate, for the campaign
tests (docs/campaigns.md, "Other implementations").

    python gated_producer.py GATE COUNTER SCENARIO TRACE

Each call appends a line to COUNTER; from the fourth call on it waits (up to ten
minutes) until the file GATE exists, then runs the reference on the scenario.  So a
test can stop a campaign at a known point, however fast or busy the machine is: with
one job, exactly three runs finish while the gate is shut.
"""

import os
import subprocess
import sys
import time

gate, counter, scenario, trace = sys.argv[1:5]
with open(counter, "a", encoding="utf-8") as f:
    f.write("run\n")
with open(counter, encoding="utf-8") as f:
    calls = f.read().count("\n")
deadline = time.monotonic() + 600
while calls > 3 and not os.path.exists(gate) and time.monotonic() < deadline:
    time.sleep(0.05)
subprocess.run([sys.executable, "-m", "graspcert", "run", scenario, "-o", trace],
               check=True, stdout=subprocess.DEVNULL)
