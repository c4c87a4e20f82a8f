"""The stiffest vibration mode of a settled pile's contact network, against the DEM's step.

    python3 docs/benchmarks/tuning/pile_modes.py RUN_DIR [KT_OVER_KN]

RUN_DIR is the output folder of `mesogeo run` (its particles.parquet and contacts.parquet;
needs pyarrow and numpy). Every contact is a normal spring k_n and a sticking tangential
spring k_t = KT_OVER_KN k_n (default 0.25, the DEM's; none on a frictionless wall), on the
disks' x, z and spin (inertia m r^2 / 2). A power iteration on M^-1/2 K M^-1/2 gives the
largest omega^2, printed in units of k_n / m_eff with m_eff half the mean disk mass: one
pair is 1, the triangular lattice's highest mode 3 (the DEM's step takes it at the
lightest disks' mass, 3 / 0.9025 = 3.32 in these units at +-5 % diameters). Undamped: the
step's damped bound falls further with the mode's damping ratio.
"""

import sys

import numpy as np
import run_tables

MU_FLOOR, MU_WALL = 0.577, 0.0  # Case 1: the particles' friction on the floor, smooth walls


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    kt = float(sys.argv[2]) if len(sys.argv) > 2 else 0.25
    p, c = run_tables.read(run, "particles", "contacts")
    slot = {d: k for k, d in enumerate(p["id"])}
    m = np.array(p["mass"])
    n = len(m)
    i = np.array([slot[d] for d in c["i"]])
    wall = np.array(c["j"]) < 0  # -1 floor, -2 and -3 the walls
    j = np.array([slot[d] if d >= 0 else 0 for d in c["j"]])
    nx, nz = np.array(c["nx"]), np.array(c["nz"])
    tx, tz = -nz, nx
    k_t = np.where(wall, np.where(np.array(c["j"]) == -1, MU_FLOOR, MU_WALL) > 0, True) * kt
    scale = np.sqrt(np.concatenate([1 / m, 1 / m, 2 / m]))  # x, z, r theta

    def stiffness(u):
        ux, uz, s = u[:n], u[n:2 * n], u[2 * n:]
        other = ~wall
        rx = np.where(other, ux[j], 0.0) - ux[i]
        rz = np.where(other, uz[j], 0.0) - uz[i]
        fn = rx * nx + rz * nz
        ft = k_t * (rx * tx + rz * tz - s[i] - np.where(other, s[j], 0.0))
        g = np.zeros(3 * n)
        for off, comp in ((0, fn * nx + ft * tx), (n, fn * nz + ft * tz)):
            np.add.at(g, off + i, -comp)
            np.add.at(g, off + j[other], comp[other])
        # K u is the gradient of the energy (k_n dn^2 + k_t dt^2) / 2.
        np.add.at(g, 2 * n + i, -ft)
        np.add.at(g, 2 * n + j[other], -ft[other])
        return g

    y = np.random.default_rng(0).standard_normal(3 * n)
    y /= np.linalg.norm(y)
    lam = 0.0
    for _ in range(4000):
        z = scale * stiffness(scale * y)
        lam = y @ z
        y = z / np.linalg.norm(z)
    w = y[:n] ** 2 + y[n:2 * n] ** 2 + y[2 * n:] ** 2
    print(f"{run}: {len(i)} contacts, {n} disks")
    print(f"largest omega^2 = {lam * m.mean() / 2:.3f} k_n / m_eff(mean) "
          f"(one pair 1, triangular lattice 3; the DEM's step: 3.32)")
    print(f"the mode spans about {1 / np.sum(w ** 2):.0f} disks")


if __name__ == "__main__":
    main()
