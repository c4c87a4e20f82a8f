//! geo-stress against packings with known answers.

use geo_core::{Boundary, Contact, Disk, Domain, Partner, Snapshot, SnapshotMeta};
use geo_stress::{
    CellKind, ControlPointSpec, DepthReference, Envelope, Tessellation, particle_stresses, sample,
};

fn meta() -> SnapshotMeta {
    SnapshotMeta {
        backend: "test".into(),
        seed: 0,
        steps: 0,
        sim_time: 0.0,
    }
}

fn disk(id: u32, x: f64, z: f64, r: f64) -> Disk {
    Disk {
        id,
        x,
        z,
        radius: r,
        mass: 1.0,
        vx: 0.0,
        vz: 0.0,
        omega: 0.0,
    }
}

/// A hexagonal packing of touching disks of radius r, `cols` x `rows`, every contact
/// carrying the compressive force `f`: a uniform isotropic stress.
fn hexagonal(cols: usize, rows: usize, r: f64, f: f64) -> Snapshot {
    let dz = 3f64.sqrt() * r;
    let width = 2.0 * r * cols as f64 + r;
    let left = -0.5 * width;
    let mut disks = Vec::new();
    for j in 0..rows {
        for i in 0..cols {
            let x = left + r + 2.0 * r * i as f64 + if j % 2 == 1 { r } else { 0.0 };
            let z = r + dz * j as f64;
            disks.push(disk(disks.len() as u32, x, z, r));
        }
    }
    let mut contacts = Vec::new();
    for a in 0..disks.len() {
        for b in a + 1..disks.len() {
            let (p, q) = (disks[a], disks[b]);
            let (dx, dz) = (q.x - p.x, q.z - p.z);
            let d = dx.hypot(dz);
            if (d - 2.0 * r).abs() < 1e-9 * r {
                let (nx, nz) = (dx / d, dz / d);
                contacts.push(Contact {
                    i: a as u32,
                    j: Partner::Disk(b as u32),
                    px: p.x + r * nx,
                    pz: p.z + r * nz,
                    nx,
                    nz,
                    fn_: f,
                    ft: 0.0,
                    overlap: 0.0,
                });
            }
        }
    }
    Snapshot {
        disks,
        contacts,
        domain: Domain { width },
        footing: None,
        gravity: 0.0,
        meta: meta(),
    }
}

#[test]
fn hexagonal_packing_under_uniform_stress() {
    let (r, f) = (0.005, 7.0);
    let s = hexagonal(12, 10, r, f);
    let stresses = particle_stresses(&s);
    let env = Envelope::of(&s, 2.0 * r);
    let t = Tessellation::new(&s, CellKind::Voronoi, &env);
    let hex_area = 2.0 * 3f64.sqrt() * r * r;
    let mut interior = 0;
    for (k, d) in s.disks.iter().enumerate() {
        let n = s
            .contacts
            .iter()
            .filter(|c| c.i as usize == k || c.j == Partner::Disk(k as u32))
            .count();
        if n != 6 {
            continue;
        }
        interior += 1;
        // Six contacts at 60 degrees: sum of n n^T = 3 I, so S = 3 r f I.
        let st = stresses[k];
        assert!((st.sxx - 3.0 * r * f).abs() < 1e-12, "{st:?}");
        assert!((st.szz - 3.0 * r * f).abs() < 1e-12, "{st:?}");
        assert!(st.sxz.abs() < 1e-12 && st.szx.abs() < 1e-12);
        // Below the surface row, every interior cell is the regular hexagon.
        if d.z < env.max_height() - 4.0 * r {
            let a = t.cells[k].area;
            assert!(
                (a / hex_area - 1.0).abs() < 1e-9,
                "cell {k}: {a} vs {hex_area}"
            );
            // sigma = S / V = 3 r f / (2 sqrt 3 r^2) = sqrt(3) f / (2 r).
            let sigma = st.szz / a;
            assert!((sigma - 3f64.sqrt() * f / (2.0 * r)).abs() < 1e-6 * sigma);
        }
    }
    assert!(interior > 50, "{interior} interior disks");
    // Radical cells of equal disks are the Voronoi cells.
    let tr = Tessellation::new(&s, CellKind::Radical, &env);
    for (a, b) in t.cells.iter().zip(&tr.cells) {
        assert!((a.area - b.area).abs() < 1e-15);
    }
}

/// A jittered, polydisperse lattice: cells must tile the packed area exactly.
fn jittered(n_cols: usize, n_rows: usize, seed: u64) -> Snapshot {
    let r = 0.005;
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut rnd = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let s = 2.2 * r;
    let width = s * n_cols as f64;
    let mut disks = Vec::new();
    for j in 0..n_rows {
        for i in 0..n_cols {
            let rad = r * (0.95 + 0.1 * rnd());
            let x = -0.5 * width + s * i as f64 + rad + rnd() * (s - 2.0 * rad);
            let z = s * j as f64 + rad + rnd() * (s - 2.0 * rad);
            disks.push(disk(disks.len() as u32, x, z, rad));
        }
    }
    Snapshot {
        disks,
        contacts: vec![],
        domain: Domain { width },
        footing: None,
        gravity: 9.81,
        meta: meta(),
    }
}

#[test]
fn cells_tile_the_packed_area() {
    let s = jittered(40, 25, 3);
    let env = Envelope::of(&s, 0.01);
    for kind in [CellKind::Voronoi, CellKind::Radical] {
        let t = Tessellation::new(&s, kind, &env);
        let total = t.total_area();
        let packed = s.domain.width * env.mean_height();
        assert!(
            (total / packed - 1.0).abs() < 1e-9,
            "{kind:?}: cells {total} vs L H {packed}"
        );
        assert!(t.cells.iter().all(|c| c.area > 0.0));
        // Each centre lies in its own cell.
        for (k, d) in s.disks.iter().enumerate() {
            if d.z < env.height_at(d.x) {
                assert!(t.cells[k].contains([d.x, d.z], 1e-12), "{kind:?} disk {k}");
            }
        }
    }
}

#[test]
fn control_point_lies_in_the_cell_it_reports() {
    let s = jittered(30, 20, 9);
    let env = Envelope::of(&s, 0.01);
    let stresses = particle_stresses(&s);
    let ids: Vec<u32> = s.disks.iter().map(|d| d.id).collect();
    for kind in [CellKind::Voronoi, CellKind::Radical] {
        let t = Tessellation::new(&s, kind, &env);
        let pts: Vec<ControlPointSpec> = (0..60)
            .map(|k| {
                ControlPointSpec::single(
                    &format!("P{k}"),
                    -0.15 + 0.3 * (k as f64 + 0.37) / 60.0,
                    0.01 + 0.15 * ((k * 7) % 60) as f64 / 60.0,
                    2.5e-5,
                )
            })
            .collect();
        let samples = sample(&pts, &t, &stresses, DepthReference::Local(&env), &ids).unwrap();
        for sm in &samples {
            let m = sm.id as usize;
            assert!(
                t.cells[m].contains([sm.x, sm.z], 1e-12),
                "{kind:?} {}",
                sm.point
            );
            let d = s.disks[m];
            assert!((sm.distance - (d.x - sm.x).hypot(d.z - sm.z)).abs() < 1e-15);
            assert!(sm.distance < 2.2 * 0.005 * 1.5, "far from its centre");
        }
    }
    // A point deeper than the packing is refused, naming it.
    let t = Tessellation::new(&s, CellKind::Voronoi, &env);
    let deep = ControlPointSpec::single("deep", 0.0, 10.0, 2.5e-5);
    let e = sample(&[deep], &t, &stresses, DepthReference::Local(&env), &ids).unwrap_err();
    assert!(e.to_string().contains("deep"));
}

#[test]
fn extensive_stress_is_translation_invariant() {
    let s = hexagonal(6, 5, 0.005, 3.0);
    let mut moved = s.clone();
    for d in &mut moved.disks {
        d.x += 0.123;
        d.z += 0.456;
    }
    for c in &mut moved.contacts {
        c.px += 0.123;
        c.pz += 0.456;
    }
    moved.contacts.push(Contact {
        i: 0,
        j: Partner::Boundary(Boundary::Floor),
        px: moved.disks[0].x,
        pz: moved.disks[0].z - 0.005,
        nx: 0.0,
        nz: -1.0,
        fn_: 0.0,
        ft: 0.0,
        overlap: 0.0,
    });
    let (a, b) = (particle_stresses(&s), particle_stresses(&moved));
    for (p, q) in a.iter().zip(&b) {
        assert!((p.sxx - q.sxx).abs() < 1e-12 && (p.szz - q.szz).abs() < 1e-12);
        assert!((p.sxz - q.sxz).abs() < 1e-12 && (p.szx - q.szx).abs() < 1e-12);
    }
}
