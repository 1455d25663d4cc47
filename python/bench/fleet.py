"""Fleet benchmark of vmm.dask.identify: a generated fleet of runs (default 2,000 runs of 5,000
samples = 1e7 samples), identified by a LocalCluster of 1 and then 2 worker processes
(127.0.0.1), one pass (filter + smooth + normal equations + exact residuals per run; the
per-sample work of every later pass is the same).

The fleet is made cheaply: the four wPCC zigzags and the pull-out are simulated once,
noise-free, with the truth model (vmm.simulate, 100 Hz, 50 s); each fleet run is one of them
with fresh Gaussian noise on x0, y0 (sigma 0.0167 m) and psi (0.167 deg), seeded by its index,
written as a run file (time x0 y0 psi delta thrust) into a temporary folder that the workers
read. Prints `name value unit` lines.

--output-error N: instead, two passes and then N iterations of the distributed output-error
refinement (vmm.dask.identify(output_error=True, oem_max_iter=N)); prints the time per
Levenberg-Marquardt iteration (from the progress lines: one map of the normal equations and one
of the trial costs each, after the first), and the client's part (adding the partials into the
dense normal matrix of nc + 6 runs parameters, the Cholesky steps).

    python python/bench/fleet.py [--runs 2000] [--seconds 50] [--workers 1,2] [--keep DIR]
    python python/bench/fleet.py --runs 200 --output-error 4"""
import argparse
import math
import os
import shutil
import sys
import tempfile
import time

import numpy as np

import vmm
import vmm.dask

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def make_fleet(folder, nruns, seconds):
    ship = vmm.Ship.read(os.path.join(ROOT, "data", "wpcc.ship"))
    truth = vmm.Model.read(os.path.join(ROOT, "data", "wpcc_mavmm.params"), ship)
    base = []
    for man in ("zigzag:10/10", "zigzag:-10/10", "zigzag:20/20", "zigzag:-20/20"):
        _, tr = vmm.simulate(ship, truth, man, speed=0.96177, thrust=10.8529, rudder_rate=14.9,
                             duration=seconds, dt=0.01)
        base.append(tr)
    # pull-out: 20 deg at 14.9 deg/s held to 25 s, then back to 0 (a replayed control run)
    t = np.arange(0, int(seconds * 100) + 1) / 100.0
    rate, a = 14.9 * math.pi / 180, 20 * math.pi / 180
    delta = np.minimum(rate * t, a)
    back = t > 25
    delta[back] = np.maximum(a - rate * (t[back] - 25), 0)
    z = np.zeros_like(t)
    ctl = vmm.Run.from_columns(time=t, x0=z, y0=z, psi=z, u=np.full_like(t, 0.96177), v=z, r=z, delta=delta,
                               thrust=np.full_like(t, 10.8529))
    _, tr = vmm.simulate(ship, truth, "replay", replay=ctl, speed=0.96177, thrust=10.8529)
    base.append(tr)
    paths, nsamples = [], 0
    for i in range(nruns):
        b = base[i % len(base)]
        rng = np.random.default_rng(1000 + i)
        n = len(b["time"])
        run = vmm.Run.from_columns(time=b["time"], x0=b["x0"] + rng.normal(0, 0.0167, n),
                                   y0=b["y0"] + rng.normal(0, 0.0167, n),
                                   psi=b["psi"] + rng.normal(0, 0.167 * math.pi / 180, n),
                                   delta=b["delta"], thrust=b["thrust"])
        p = os.path.join(folder, "run%05d.csv" % i)
        run.write(p)
        paths.append(p)
        nsamples += n
    return ship, paths, nsamples


def _cpu_s():
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_utime + resource.getrusage(resource.RUSAGE_SELF).ru_stime


def oem_bench(c, w, ship, paths, iters, rate):
    stamps, cpu, load = [], [], []

    def progress(line):
        if line.startswith("output-error"):
            stamps.append(time.time())
        if line.startswith("output-error refinement of") or line.startswith("output-error iteration %d:" % iters):
            cpu.append(sum(c.run(_cpu_s).values()))
            load.append(os.getloadavg()[0])
    stats = {}
    t0 = time.time()
    res = vmm.dask.identify(c, paths, ship, kind="mavmm", output_error=True, oem_max_iter=iters,
                            progress=progress, oem_stats=stats)
    dt = time.time() - t0
    nc = len([n for n, f in res.regressed.flags().items() if f == "free"])
    per = [b - a for a, b in zip(stamps[1:], stamps[2:])]  # iteration 2 onwards
    rate[w] = 1 / (sum(per) / len(per))
    print("oem_params %d parameters" % (nc + 6 * len(paths)))
    print("oem_total_%dw %.1f s" % (w, dt))
    print("oem_first_iteration_%dw %.1f s" % (w, stamps[1] - stamps[0]))
    print("oem_s_per_iteration_%dw %.2f s" % (w, sum(per) / len(per)))
    print("oem_evaluations_%dw %d maps (%d with normal equations)" % (w, stats["evaluations"], stats["normal"]))
    print("oem_client_%dw %.2f s" % (w, stats["client_s"]))
    print("oem_iterations_%dw %d" % (w, res.oem["iterations"]))
    # the workers' CPU time over the refinement: what the shared cores gave them
    print("oem_worker_cpu_per_iteration_%dw %.2f s" % (w, (cpu[1] - cpu[0]) / (len(stamps) - 1)))
    print("oem_worker_cpu_share_%dw %.2f cores" % (w, (cpu[1] - cpu[0]) / (stamps[-1] - stamps[0])))
    print("oem_load_average_%dw %.1f" % (w, sum(load) / len(load)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--seconds", type=float, default=50)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--keep", default=None)
    ap.add_argument("--output-error", type=int, default=0)
    a = ap.parse_args()
    from distributed import Client, LocalCluster
    folder = a.keep or tempfile.mkdtemp(prefix="vmm-fleet-")
    os.makedirs(folder, exist_ok=True)
    try:
        t0 = time.time()
        ship, paths, nsamples = make_fleet(folder, a.runs, a.seconds)
        print("fleet_runs %d runs" % len(paths))
        print("fleet_samples %d samples" % nsamples)
        print("fleet_generate %.1f s" % (time.time() - t0))
        rate = {}
        for w in [int(x) for x in a.workers.split(",")]:
            if a.output_error:
                with LocalCluster(n_workers=w, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cl, Client(cl) as c:
                    oem_bench(c, w, ship, paths, a.output_error, rate)
                continue
            with LocalCluster(n_workers=w, threads_per_worker=1, processes=True, host="127.0.0.1",
                              dashboard_address=None) as cl, Client(cl) as c:
                t0 = time.time()
                res = vmm.dask.identify(c, paths, ship, kind="mavmm", passes=1)
                dt = time.time() - t0
            rate[w] = nsamples / dt
            print("fleet_identify_%dw %.1f s" % (w, dt))
            print("fleet_samples_per_s_per_worker_%dw %.0f samples/s" % (w, rate[w] / w))
            print("fleet_us_per_sample_%dw %.2f us" % (w, 1e6 * w / rate[w]))
            assert res.nsamples > 0.9 * nsamples
        if 1 in rate and 2 in rate:
            print("%s_speedup_1_to_2 %.2f x" % ("oem" if a.output_error else "fleet", rate[2] / rate[1]))
    finally:
        if not a.keep:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
