//! Benchmark: per-particle stresses plus the tessellation for 5000 and 50 000 disks.
//!
//! ```text
//! cargo run --release --example bench_stress
//! ```
//! The 5000-disk packing is a settled Case 1 pour (rapier, fast); the 50 000-disk one tiles
//! it ten times side by side in a box ten times as wide. Prints the median of 5 repetitions
//! of each stage, in ms.

use std::time::Instant;

use mesogeo::SceneConfig;
use mesogeo::geo_core::{Domain, Snapshot};
use mesogeo::geo_stress::{CellKind, Envelope, Tessellation, depth_profile, particle_stresses};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/case1_gravity.toml");

fn tile(s: &Snapshot, copies: usize) -> Snapshot {
    let l = s.domain.width;
    let w = l * copies as f64;
    let mut out = Snapshot {
        disks: Vec::new(),
        contacts: Vec::new(),
        domain: Domain { width: w },
        footing: None,
        gravity: s.gravity,
        meta: s.meta.clone(),
    };
    for k in 0..copies {
        let dx = -0.5 * w + (k as f64 + 0.5) * l;
        let off = out.disks.len() as u32;
        out.disks.extend(s.disks.iter().map(|d| {
            let mut d = *d;
            d.id += off;
            d.x += dx;
            d
        }));
        out.contacts.extend(s.contacts.iter().map(|c| {
            let mut c = *c;
            c.i += off;
            if let mesogeo::geo_core::Partner::Disk(j) = c.j {
                c.j = mesogeo::geo_core::Partner::Disk(j + off);
            }
            c.px += dx;
            c
        }));
    }
    out
}

fn median_ms(mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..5)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[2]
}

fn main() {
    let cfg = SceneConfig::load(std::path::Path::new(SCENE), &[]).expect("scene");
    let pour = mesogeo::geo_sim::scene::pour::pour(&cfg, 1, &mut |_| {}).expect("settles");
    println!(
        "| disks | stresses ms | envelope ms | Voronoi ms | radical ms | profile ms | total (Voronoi) ms |"
    );
    println!("|---|---|---|---|---|---|---|");
    for copies in [1, 10] {
        let s = tile(&pour.snapshot, copies);
        let st = median_ms(|| {
            std::hint::black_box(particle_stresses(&s));
        });
        let env = Envelope::of(&s, 0.01);
        let en = median_ms(|| {
            std::hint::black_box(Envelope::of(&s, 0.01));
        });
        let vo = median_ms(|| {
            std::hint::black_box(Tessellation::new(&s, CellKind::Voronoi, &env));
        });
        let ra = median_ms(|| {
            std::hint::black_box(Tessellation::new(&s, CellKind::Radical, &env));
        });
        let t = Tessellation::new(&s, CellKind::Voronoi, &env);
        let stresses = particle_stresses(&s);
        let h = env.mean_height();
        let pr = median_ms(|| {
            std::hint::black_box(depth_profile(
                &t,
                &stresses,
                s.domain.left(),
                s.domain.right(),
                h,
                0.02,
                0.02,
            ));
        });
        println!(
            "| {} | {st:.2} | {en:.2} | {vo:.2} | {ra:.2} | {pr:.2} | {:.2} |",
            s.disks.len(),
            st + en + vo
        );
    }
}
