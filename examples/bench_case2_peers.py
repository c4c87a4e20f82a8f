# YADE's half of `bench_case2_peers`: one reduced Case 2 loading of a bed that mesogeo's DEM
# deposited, in the study's engine. Run as `yade -n -x bench_case2_peers.py key=value ...`
# in a folder holding `bed.txt` (x z r vx vz per disk, m and m/s). The disks are spheres
# confined to the plane (blockedDOFs "zXY", each given the disk's mass per metre), frictionless
# FrictMat with Law2_ScGeom_FrictPhys_CundallStrack, NewtonIntegrator damping 0.2 (YADE's
# default local damping), smooth walls, the DEM's time step. The footing is a box 2a wide.
#   protocol=push: it moves down at `speed` from `gap` above the highest disk under it and
#     stops at the first record-interval mean reaction >= `load` ("triggered") or at
#     `max_travel` past its first contact ("travel_limit").
#   protocol=dead: it is placed touching the highest disk under it and is a free body
#     (vertical translation only) of mass `mass` under a force ramped from 0 to `load` over
#     `ramp` (its weight is part of the load), damped by the integrator like every body. It is
#     "held" when, at three successive checks, the check-mean reaction is within `tol` of the
#     load, the footing's mean speed is below the disks' kinetic energy limit and the disks'
#     kinetic energy ratio is below `ke`; "punched_through" past `max_travel`; "not_held" at
#     `max_time` after first contact.
# Prints "REC time travel reaction" at each record (reaction: the record-interval mean of
# the soil's vertical force on the footing, N/m, sampled every 10 steps; time and travel from
# the first contact, to within a chunk of 200 steps) and one "END" line.
import math, sys, time

a = dict(arg.split('=', 1) for arg in sys.argv[1:])
num = lambda k: float(a[k])
protocol = a['protocol']
speed, load, ramp = num('speed'), num('load'), num('ramp')
max_travel, max_time = num('max_travel'), num('max_time')
record, check, tol, ke_limit = num('record'), num('check'), num('tol'), num('ke')
half, xf, half_w, height, mass = num('half'), num('xf'), num('half_width'), num('height'), num('mass')
rho, g, dt, gap, diameter = num('rho'), num('g'), num('dt'), num('gap'), num('diameter')

mat = O.materials.append(FrictMat(young=num('young'), poisson=0.25, frictionAngle=0.0,
                                  density=1000.0))
disks = []
for line in open('bed.txt'):
    x, z, r, vx, vz = map(float, line.split())
    b = O.bodies.append(utils.sphere((x, z, 0.0), r, material=mat))
    s = O.bodies[b].state
    s.blockedDOFs = 'zXY'
    s.mass = rho * math.pi * r * r
    s.inertia = (0.5 * s.mass * r * r,) * 3
    s.vel = (vx, vz, 0.0)
    disks.append(b)
for pos, axis in ((-half, 0), (half, 0), (0.0, 1)):
    O.bodies.append(utils.wall(pos, axis, material=mat))
top = max(O.bodies[i].state.pos[1] + O.bodies[i].shape.radius for i in disks
          if abs(O.bodies[i].state.pos[0] - xf) < half_w + O.bodies[i].shape.radius)
fid = O.bodies.append(utils.box((xf, top + gap + 0.5 * height, 0.0),
                                (half_w, 0.5 * height, 0.02), fixed=True, material=mat))
foot = O.bodies[fid]
foot.state.vel = (0.0, -speed, 0.0)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb(), Bo1_Box_Aabb()],
                          verletDist=0.1 * diameter),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom(),
                     Ig2_Box_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping=0.2, gravity=(0.0, -g, 0.0)),
]
O.dt = dt
m_mean = sum(O.bodies[i].state.mass for i in disks) / len(disks)
# The disks' kinetic energy limit as a speed: 0.5 m v^2 = ke m g D.
v_rest = math.sqrt(2.0 * ke_limit * g * diameter)


def reaction():
    """The soil's vertical force on the footing, N/m (up positive)."""
    total = 0.0
    for i in O.interactions.withBody(fid):
        if not i.isReal:
            continue
        f = i.phys.normalForce + i.phys.shearForce
        # The law adds -f to id1 and +f to id2.
        total += -f[1] if i.id1 == fid else f[1]
    return total


def ke_ratio():
    e = sum(0.5 * O.bodies[i].state.mass * O.bodies[i].state.vel.squaredNorm() for i in disks)
    return e / len(disks) / (m_mean * g * diameter)


def bottom():
    return foot.state.pos[1] - 0.5 * height


acc = [0.0, 0]


def sample():
    """Run by the integrator's thread every 10 steps: the reaction's running sum."""
    acc[0] += reaction()
    acc[1] += 1


O.engines = O.engines + [PyRunner(iterPeriod=10, command='sample()')]
# Steps in chunks (each O.run hands the steps to YADE's own thread and waits: small chunks
# spend their time in those hand-overs on a busy machine).
CHUNK = 200
t_start = time.time()
contact_at, t_contact = None, None
if protocol == 'dead':
    # Placed touching the highest disk under it, at rest, free from the start.
    foot.state.pos = (xf, top + 0.5 * height, 0.0)
    foot.state.vel = (0.0, 0.0, 0.0)
    foot.state.blockedDOFs = 'xzXYZ'
    foot.state.mass = mass
    contact_at, t_contact = top, O.time
rec_sum, rec_n, rec_t = 0.0, 0, O.time
chk_sum, chk_n, chk_t, chk_y = 0.0, 0, O.time, top
held_checks, peak, peak_travel = 0, 0.0, 0.0
outcome, last = None, 0.0
while outcome is None:
    if protocol == 'dead':
        applied = load * min(1.0, (O.time - t_contact) / ramp)
        O.forces.setPermF(fid, (0.0, -(applied - mass * g), 0.0))
    O.run(CHUNK, True)
    s, k = acc
    acc[0], acc[1] = 0.0, 0
    if contact_at is None:
        if s <= 0.0:
            continue
        contact_at, t_contact = bottom(), O.time
        rec_sum, rec_n, rec_t = 0.0, 0, O.time
        continue
    t = O.time - t_contact
    travel = contact_at - bottom()
    rec_sum, rec_n = rec_sum + s, rec_n + k
    chk_sum, chk_n = chk_sum + s, chk_n + k
    if O.time - rec_t >= record:
        last = rec_sum / max(rec_n, 1)
        print('REC', t, travel, last)
        if last > peak:
            peak, peak_travel = last, travel
        rec_sum, rec_n, rec_t = 0.0, 0, O.time
        if protocol == 'push' and last >= load:
            outcome = 'triggered'
    if travel >= max_travel:
        outcome = outcome or ('travel_limit' if protocol == 'push' else 'punched_through')
    if protocol == 'push' and outcome is None and t >= max_time:
        outcome = 'time_limit'
    if protocol == 'dead' and O.time - chk_t >= check:
        mean = chk_sum / max(chk_n, 1)
        v = abs(bottom() - chk_y) / (O.time - chk_t)
        ok = t > ramp and abs(mean - load) <= tol * load and v <= v_rest and ke_ratio() <= ke_limit
        held_checks = held_checks + 1 if ok else 0
        if held_checks >= 3:
            outcome = 'held'
        elif t >= max_time:
            outcome = 'not_held'
        chk_sum, chk_n, chk_t, chk_y = 0.0, 0, O.time, bottom()
print('END', outcome, contact_at - bottom(), last, peak, peak_travel, ke_ratio(),
      utils.unbalancedForce(), O.time - t_contact, time.time() - t_start)
