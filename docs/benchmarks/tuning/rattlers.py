"""Where a settled pour's rattlers are: on the floor or in the pile.

    python3 docs/benchmarks/tuning/rattlers.py RUN_DIR [RUN_DIR ...]

RUN_DIR is the output folder of `mesogeo run` (its particles.parquet and
contacts.parquet; needs pyarrow). A rattler is a disk with fewer than two contacts
carrying force (fn > 0, walls and floor included), as `rattler_fraction` in
summary.parquet counts it. A floor disk is one whose bottom lies within 1e-4 m of the
floor (z = 0). A *patch* is what a pour stopped while a group of disks near the surface
still slid: at least PATCH rattlers in the pile, not on the floor; the last line counts the
runs with one, with a 95 % Wilson interval over the runs.
"""

import math
import statistics
import sys

import run_tables

# In-pile rattlers from which a run counts as stopped with a sliding patch: the two such
# pours of seeds 1-8 had 28 and 35, the other six 2-6 (`docs/benchmarks/tuning.md`).
PATCH = 15

# How far below the pile's top a rattler counts as near the surface, m.
NEAR_TOP = 0.15


def describe(run):
    p, c = run_tables.read(run, "particles", "contacts")
    n = len(p["id"])
    slot = {d: k for k, d in enumerate(p["id"])}
    loaded = [0] * n
    for i, j, fn in zip(c["i"], c["j"], c["fn"]):
        if fn > 0:
            loaded[slot[i]] += 1
            if j >= 0:  # a disk; negative j is a boundary
                loaded[slot[j]] += 1
    rattlers = [k for k in range(n) if loaded[k] < 2]
    floor = {k for k in range(n) if p["z"][k] - p["radius"][k] < 1e-4}
    on_floor = [k for k in rattlers if k in floor]
    speed = [math.hypot(vx, vz) for vx, vz in zip(p["vx"], p["vz"])]
    ke = [m * v * v for m, v in zip(p["mass"], speed)]
    total_ke = sum(ke) or 1.0
    # Rolling without slip on the floor: omega r = -vx (counter-clockwise positive).
    slip = [
        abs(p["omega"][k] * p["radius"][k] + p["vx"][k]) / max(abs(p["vx"][k]), 1e-30)
        for k in on_floor
    ]
    top = max(z + r for z, r in zip(p["z"], p["radius"]))
    in_pile = [k for k in rattlers if k not in floor]
    near_top = [k for k in in_pile if top - p["z"][k] < NEAR_TOP]
    print(f"{run}: {n} disks, {len(rattlers)} rattlers ({len(rattlers) / n:.4f})")
    print(f"  on the floor: {len(on_floor)} of the {len(floor)} floor disks; in the pile: "
          f"{len(in_pile)}, {len(near_top)} of them within {NEAR_TOP} m of the top")
    if rattlers:
        print(f"  speed, median: all disks {statistics.median(speed):.3g} m/s, rattlers "
              f"{statistics.median(speed[k] for k in rattlers):.3g} m/s; rattlers' share "
              f"of the kinetic energy {sum(ke[k] for k in rattlers) / total_ke:.3f}")
    if on_floor:
        print(f"  floor rattlers: |omega r + vx| / |vx| median {statistics.median(slip):.3g} "
              f"(0: rolling without slip), |vx| median "
              f"{statistics.median(abs(p['vx'][k]) for k in on_floor):.3g} m/s")
    return len(in_pile) >= PATCH


def wilson(k, n, z=1.96):
    """The 95 % Wilson score interval of a proportion k / n."""
    centre = (k + z * z / 2) / (n + z * z)
    half = z * math.sqrt(k * (n - k) / n + z * z / 4) / (n + z * z)
    return centre - half, centre + half


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    runs = sys.argv[1:]
    patches = sum(describe(run) for run in runs)
    lo, hi = wilson(patches, len(runs))
    print(f"runs with {PATCH} or more rattlers in the pile (a sliding patch): {patches} of "
          f"{len(runs)} ({patches / len(runs):.3f}, 95 % [{lo:.3f}, {hi:.3f}])")
