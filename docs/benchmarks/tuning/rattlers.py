"""Where a settled pour's rattlers are: on the floor or in the pile.

    python3 docs/benchmarks/tuning/rattlers.py RUN_DIR [RUN_DIR ...]

RUN_DIR is the output folder of `mesogeo run` (its particles.parquet and
contacts.parquet; needs pyarrow). A rattler is a disk with fewer than two contacts
carrying force (fn > 0, walls and floor included), as `rattler_fraction` in
summary.parquet counts it. A floor disk is one whose bottom lies within 1e-4 m of the
floor (z = 0).
"""

import math
import statistics
import sys

import run_tables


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
    print(f"{run}: {n} disks, {len(rattlers)} rattlers ({len(rattlers) / n:.4f})")
    print(f"  on the floor: {len(on_floor)} of the {len(floor)} floor disks; in the pile: "
          f"{len(rattlers) - len(on_floor)}")
    if rattlers:
        print(f"  speed, median: all disks {statistics.median(speed):.3g} m/s, rattlers "
              f"{statistics.median(speed[k] for k in rattlers):.3g} m/s; rattlers' share "
              f"of the kinetic energy {sum(ke[k] for k in rattlers) / total_ke:.3f}")
    if on_floor:
        print(f"  floor rattlers: |omega r + vx| / |vx| median {statistics.median(slip):.3g} "
              f"(0: rolling without slip), |vx| median "
              f"{statistics.median(abs(p['vx'][k]) for k in on_floor):.3g} m/s")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for run in sys.argv[1:]:
        describe(run)
