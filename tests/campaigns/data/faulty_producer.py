"""A small faulty external producer for the campaign tests (docs/campaigns.md,
"Other implementations").

    python faulty_producer.py SCENARIO TRACE

It runs the reference on the scenario and then, depending on the scenario's sensor
radius, misbehaves the way another implementation might:

* radius 0.3: forges the end record's claim (the verifier must REJECT the trace);
* radius 0.35: drops the last sense event's forbidden points (REJECTED too);
* radius 0.45: exits with status 3 and a message, writing no trace (a crash);
* radius 0.55: sleeps past any test's timeout;
* anything else: an honest trace.
"""

import json
import subprocess
import sys
import time
import tomllib

scenario, trace = sys.argv[1], sys.argv[2]
with open(scenario, "rb") as f:
    radius = tomllib.load(f)["sensor"]["radius"]
if radius == 0.45:
    print("faulty producer: out of cheese", file=sys.stderr)
    sys.exit(3)
if radius == 0.55:
    time.sleep(600)  # the campaign kills it at its timeout
subprocess.run([sys.executable, "-m", "graspcert", "run", scenario, "-o", trace],
               check=True, stdout=subprocess.DEVNULL)
if radius in (0.3, 0.35):
    with open(trace, encoding="utf-8") as f:
        records = [json.loads(line) for line in f]
    if radius == 0.3:
        end = records[-1]
        end["claim"] = "cannot-grasp" if end["claim"] == "grasped" else "grasped"
    else:
        last = max(i for i, r in enumerate(records)
                   if r.get("type") == "sense" and r["forbidden"])
        records[last]["forbidden"] = []
    with open(trace, "w", encoding="utf-8") as f:
        for r in records:
            f.write(json.dumps(r, separators=(",", ":")) + "\n")
