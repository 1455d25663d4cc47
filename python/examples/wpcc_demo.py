"""The wPCC demo (make demo) from Python: identify the MAVMM from the four zigzags and the
pull-out of data/wpcc_sim with the output-error refinement, print the coefficient table as
`vmm identify` does, and predict the 35 deg turning circle with it.
Run from the repository root after `make data`:  python python/examples/wpcc_demo.py [--out P]"""
import os
import sys

import vmm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RUNS = [os.path.join("data", "wpcc_sim", n + ".csv")
        for n in ("zigzag_10_10", "zigzag_-10_10", "zigzag_20_20", "zigzag_-20_20", "pullout_20")]

os.chdir(ROOT)
ship = vmm.Ship.read("data/wpcc.ship")
res = vmm.identify(ship, RUNS, kind="mavmm", output_error=True)
if "--out" in sys.argv:
    res.model.write(sys.argv[sys.argv.index("--out") + 1])
print("# the avmm used for filtering has these terms fixed at 0 (collinear): %s" % res.filter_dropped)
print("# %s coefficients (prime units)" % res.model.kind)
print("%-18s %14s %12s %12s" % ("name", "value", "se", "value*1000"))
for name, value, se, flag in res.model.table():
    mark = {"fixed": "  fixed", "tied": "  tied"}.get(flag, "")
    print("%-18s %14.6e %12.4e %12.4f%s" % (name, value, se, 1000 * value, mark))
truth = vmm.Model.read("data/wpcc_mavmm.params", ship)
for label, model in (("truth", truth), ("identified", res.model)):
    m = vmm.predict(ship, model, "turning:35", speed=0.96177, thrust=10.8529, rudder_rate=14.9)
    print("# turning 35 deg, %-10s: advance %.4f m, tactical diameter %.4f m" % (label, m.advance,
                                                                                 m.tactical_diameter))
