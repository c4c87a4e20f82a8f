//! Case 2 on a small packing: the footing servo reaches and holds its load, the packing
//! carries it to the floor, and the stress under the footing follows Flamant.
//!
//! 300 frictionless disks (as Case 2) in a 0.2 m box, a 4 D wide footing and a pressure that
//! such a shallow packing can carry. Both backends (the DEM at E = 1e7 Pa, as in
//! `backends.rs`, so that its explicit steps stay few).

mod common;

use common::{no_progress, scene_toml};
use mesogeo::SceneConfig;
use mesogeo::geo_core::{Boundary, Partner};
use mesogeo::geo_sim::scene::footing::{RECORDS_PER_CHECK, footing};

const BACKENDS: [&str; 2] = ["rapier", "dem"];

fn footing_scene(kind: &str, extra: &[&str]) -> SceneConfig {
    let mut text = scene_toml("footing", 5, 300, 0.2);
    text.push_str(
        "\n[footing]\nwidth = 0.04\npressure = 5000.0\n\
         [[control_points]]\nname = \"O\"\nx = 0.0\ndepth = 0.04\narea = 2.5e-5\n",
    );
    let mut o = vec![
        format!("backend.kind=\"{kind}\""),
        "particles.friction_angle=0.0".to_string(),
    ];
    if kind == "dem" {
        o.push("particles.youngs_modulus=1e7".into());
        // YADE's quasi-static damping: with the default 0.05 the recorded load of this
        // shallow frictionless packing rattles past the tolerance the servo is held to
        // (measured with the dead-load servo: a peak of 214.3 on 200 at 0.05).
        o.push("backend.local_damping=0.2".into());
    }
    o.extend(extra.iter().map(|s| s.to_string()));
    SceneConfig::from_toml_str(&text, "footing test", &o).expect("valid footing scene")
}

#[test]
fn the_load_is_reached_held_and_carried_to_the_floor() {
    for kind in BACKENDS {
        let cfg = footing_scene(kind, &[]);
        let o = footing(&cfg, 5, &mut no_progress()).expect("the footing settles");
        let tol = cfg.footing.as_ref().unwrap().load_tolerance;
        assert!(
            (o.load / o.target_load - 1.0).abs() < 0.02,
            "{kind}: load {} target {}",
            o.load,
            o.target_load
        );
        // The ramp does not swing past the target: over twice the ramp time the recorded
        // load stays within the tolerance. Later, a footing creeping on a few contacts of
        // this shallow frictionless packing rattles by a little more (a record mean of
        // 1.026 x 2ap at 1.74 s, 15 mm down on 5 contacts, on the DEM), which the rest
        // criterion's held checks exclude; it never passes by three tolerances.
        let ramp = 2.0 * cfg.footing.as_ref().unwrap().ramp_time;
        let ramp_peak = o
            .history
            .iter()
            .filter(|r| r.time <= ramp)
            .map(|r| r.load)
            .fold(0.0, f64::max);
        assert!(
            ramp_peak <= o.target_load * (1.0 + tol),
            "{kind}: ramp peak {ramp_peak} target {}",
            o.target_load
        );
        assert!(
            o.peak_load <= o.target_load * (1.0 + 3.0 * tol),
            "{kind}: peak {} target {}",
            o.peak_load,
            o.target_load
        );
        // Held, without oscillating: over the checks that ended the run every recorded
        // load is within the tolerance, and the footing has come to a stop.
        let end = o.history.last().expect("a load history").time;
        let hold = f64::from(cfg.settle.consecutive_checks) * cfg.settle.check_interval;
        // The records of the held checks' intervals (the one at end - hold closed the
        // interval of the check before them).
        let record = cfg.settle.check_interval / RECORDS_PER_CHECK as f64;
        let tail: Vec<_> = o
            .history
            .iter()
            .filter(|r| r.time > end - hold + 0.5 * record)
            .collect();
        assert!(tail.len() >= 10, "{kind}: {} records", tail.len());
        for r in &tail {
            assert!(
                (r.load / o.target_load - 1.0).abs() < tol,
                "{kind}: load {} at t = {}",
                r.load,
                r.time
            );
        }
        // At rest: its mean speed over the held checks (a dead-loaded footing's velocity at
        // a single step rattles with the grains under it).
        let (first, last) = (tail[0], tail[tail.len() - 1]);
        let v_mean = (last.settlement - first.settlement).abs() / (last.time - first.time);
        let speed = cfg.footing.as_ref().unwrap().speed;
        assert!(
            v_mean < 0.05 * speed,
            "{kind}: footing still moving at {v_mean} m/s"
        );
        let s = &o.snapshot;
        assert_eq!(s.footing.map(|f| f.x), Some(0.0));
        // The snapshot's footing contacts carry the load the servo held at the last record.
        let held = last.load;
        assert!(
            (o.load / held - 1.0).abs() < 0.5 * tol,
            "{kind}: snapshot load {} against the last record's {held}",
            o.load
        );
        // Vertical balance: the floor carries the weight plus the footing load.
        let ratio = s.floor_reaction() / (s.weight() + o.load);
        assert!(
            (ratio - 1.0).abs() < 0.01,
            "{kind}: floor / (W + F) = {ratio}"
        );
        // The footing's contacts are output with j = -4 and push the disks down.
        let under: Vec<_> = s
            .contacts
            .iter()
            .filter(|c| c.j == Partner::Boundary(Boundary::Footing))
            .collect();
        assert!(!under.is_empty(), "{kind}: no footing contact");
        assert!(under.iter().all(|c| c.force_on_i()[1] <= 1e-9), "{kind}");
        assert!(
            o.settlement > 0.0 && o.settlement < 0.04,
            "{kind}: {}",
            o.settlement
        );
    }
}

/// Below the footing the vertical stress exceeds gamma z by roughly the strip-load ratio of
/// Flamant's solution, in a 3 D window at mid-depth under the centre.
#[test]
fn the_stress_under_the_footing_follows_flamant() {
    for kind in BACKENDS {
        let cfg = footing_scene(kind, &[]);
        let e = mesogeo::run_experiment(&cfg, 0, 5, &mut no_progress()).expect("experiment");
        let o = e.points.iter().find(|p| p.name == "O").expect("point O");
        let f = e.footing.as_ref().expect("footing measures");
        let gamma = e.gravity_fit.as_ref().expect("gravity fit").gamma;
        let g = gamma * o.depth;
        let measured = (o.measured.szz - g) / g;
        let theory = (o.theory.szz - g) / g;
        eprintln!(
            "{kind}: load ratio measured {measured:.3} theory {theory:.3}; s {:.3} vs {:.3}; \
             settlement {:.4}",
            o.measured.principal().shear_ratio,
            o.theory.principal().shear_ratio,
            f.settlement
        );
        assert!(theory > 1.0, "{kind}: the load matters at O ({theory})");
        assert!(
            measured > 0.5 * theory && measured < 1.5 * theory,
            "{kind}: sigma_zz,p / sigma_zz,g measured {measured}, Flamant {theory}"
        );
        assert!(e.summary.footing_load.is_finite() && e.summary.footing_settlement > 0.0);
    }
}

/// Ten times what this packing can carry: the footing sinks past its limit and the run ends
/// with an error that says so, not with an endless servo.
#[test]
fn a_load_the_packing_cannot_carry_is_an_error() {
    let cfg = footing_scene("rapier", &["footing.pressure=50000.0"]);
    let e = footing(&cfg, 5, &mut no_progress()).expect_err("must fail");
    let msg = e.to_string();
    assert!(
        msg.contains("punched through") || msg.contains("reached the floor"),
        "{msg}"
    );
    assert!(msg.contains("footing.pressure"), "{msg}");
}

/// Control points given by a load ratio land where the theory gives that ratio; a ratio the
/// strip load cannot reach at that depth is refused, naming the field.
#[test]
fn ratio_points_are_placed_by_the_theory() {
    use mesogeo::geo_stats::theory::{strip_load, unit_weight};
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/case2_footing.toml"
    ))
    .unwrap();
    let cfg = SceneConfig::from_toml_str(&text, "case2", &[]).unwrap();
    let pts = mesogeo::points::resolve_control_points(&cfg).unwrap();
    let ft = cfg.footing.as_ref().unwrap();
    let gamma = unit_weight(ft.reference_porosity, 2600.0, 9.81);
    let names: Vec<_> = pts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["O", "A", "B"]);
    for (p, ratio) in pts[1..].iter().zip([2.15, 0.65]) {
        let s = strip_load(ft.pressure, -0.5 * ft.width, 0.5 * ft.width, p.x, p.depth);
        assert!(
            (s.szz / (gamma * p.depth) - ratio).abs() < 1e-6,
            "{}",
            p.name
        );
    }
    assert!(pts[1].x < 0.0 && pts[2].x > 0.0 && pts[2].x > -pts[1].x);
    let bad = SceneConfig::from_toml_str(&text, "case2", &["control_points.1.ratio=50.0".into()])
        .unwrap();
    let e = mesogeo::points::resolve_control_points(&bad)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("control_points[1].ratio") && e.contains("centre-line"),
        "{e}"
    );
}

/// The study's protocol: pushed at a constant speed, the footing stops at the first step
/// whose reaction reaches 2ap, and is measured there, moving; on both backends.
#[test]
fn a_push_stops_at_the_first_reading_of_2ap() {
    use mesogeo::geo_sim::scene::footing::FootingEnd;
    for kind in BACKENDS {
        let cfg = footing_scene(kind, &["footing.protocol=\"push\"", "footing.speed=0.05"]);
        let o = footing(&cfg, 5, &mut no_progress()).expect("the push ends");
        assert_eq!(o.end, FootingEnd::Triggered, "{kind}");
        assert!(
            o.trigger_load >= o.target_load,
            "{kind}: {}",
            o.trigger_load
        );
        // The first reading past 2ap: the peak is that reading.
        assert_eq!(o.peak_load, o.trigger_load, "{kind}");
        assert!(o.travel > 0.0 && o.travel < 0.04, "{kind}: {}", o.travel);
        // Pushed, not stopped: the footing still moves at the push speed.
        assert_eq!(o.velocity, -0.05, "{kind}");
        // The snapshot is the state of the trigger: its footing contacts carry about the
        // load that triggered (a step apart on the DEM: the snapshot's forces are those the
        // next step applies).
        assert!(
            (o.load / o.trigger_load - 1.0).abs() < 0.25,
            "{kind}: snapshot load {} against the trigger's {}",
            o.load,
            o.trigger_load
        );
        let last = o.history.last().expect("a history");
        assert!((last.settlement - o.settlement).abs() < 1e-12, "{kind}");
    }
}

/// A push whose packing cannot reach 2ap within `max_settlement` of travel ends with that
/// outcome and the largest load it reached, not with an error nor an endless run; the
/// `record` trigger reads record means.
#[test]
fn a_push_that_cannot_reach_2ap_ends_at_the_travel_limit() {
    use mesogeo::geo_sim::scene::footing::FootingEnd;
    for kind in BACKENDS {
        let cfg = footing_scene(
            kind,
            &[
                "footing.protocol=\"push\"",
                "footing.trigger=\"record\"",
                "footing.speed=0.05",
                "footing.pressure=1e7",
                "footing.max_settlement=0.004",
            ],
        );
        let o = footing(&cfg, 5, &mut no_progress()).expect("the push ends");
        assert_eq!(o.end, FootingEnd::TravelLimit, "{kind}");
        assert!(o.trigger_load.is_nan(), "{kind}");
        assert!(
            o.travel > 0.004 && o.travel < 0.0045,
            "{kind}: {}",
            o.travel
        );
        assert!(o.peak_load > 0.0 && o.peak_load < o.target_load, "{kind}");
        assert!(o.peak_travel > 0.0 && o.peak_travel <= o.travel, "{kind}");
        // Record means: the peak is one of the history's loads.
        assert!(
            o.history.iter().any(|r| r.load == o.peak_load),
            "{kind}: peak {} is no record",
            o.peak_load
        );
    }
}

/// One depth reference: in Case 2 a sample and the theory beside it refer to the same
/// point, `depth` below the deposited packing's mean surface (before the footing), not
/// below the local surface (under a sunk footing: its base).
#[test]
fn samples_and_theory_share_the_deposited_surface() {
    let cfg = footing_scene("rapier", &[]);
    let e = mesogeo::run_experiment(&cfg, 0, 5, &mut no_progress()).expect("experiment");
    let h0 = e.summary.surface_reference;
    let f = e.footing.as_ref().expect("footing measures");
    assert!(f.settlement > 1e-3, "the footing sank: {}", f.settlement);
    for s in &e.samples {
        let c = e
            .points
            .iter()
            .find(|p| p.name == s.point)
            .expect("a control row per sample");
        assert!(
            (s.z - (h0 - s.depth)).abs() < 1e-12,
            "{}: {} {}",
            s.point,
            s.z,
            h0
        );
        assert_eq!(
            s.z, c.z,
            "{}: sample and theory at different heights",
            s.point
        );
    }
    // The theory's gravity term is gamma times that same depth.
    let o = e.points.iter().find(|p| p.name == "O").expect("O");
    let gamma = e.gravity_fit.as_ref().expect("fit").gamma;
    let flamant = mesogeo::geo_stats::theory::strip_load(
        f.load / f.geometry.half_width / 2.0,
        -f.geometry.half_width,
        f.geometry.half_width,
        0.0,
        f.geometry.bottom - o.z,
    );
    let expect = gamma * o.depth + flamant.szz;
    assert!(
        (o.theory.szz / expect - 1.0).abs() < 0.05,
        "theory {} against gamma d + Flamant {expect} at the point",
        o.theory.szz
    );
}

/// Pour once, load many: a DEM loading from a saved bed (through its Parquet files)
/// continues bit for bit as the run that poured it.
#[test]
fn a_dem_bed_loads_bit_for_bit_as_the_run_that_poured_it() {
    use mesogeo::geo_sim::scene::footing::{deposit_bed, load, restore_bed};
    let cfg = footing_scene("dem", &["footing.protocol=\"push\"", "footing.speed=0.05"]);
    let bed = deposit_bed(&cfg, 5, &mut no_progress(), &mut None).expect("bed");
    let tmp = tempfile::tempdir().unwrap();
    let (mut disks, mut springs) = mesogeo::geo_io::bed_frames(&bed.checkpoint).unwrap();
    mesogeo::geo_io::write_parquet_atomic(&mut disks, &tmp.path().join("bed.parquet")).unwrap();
    mesogeo::geo_io::write_parquet_atomic(&mut springs, &tmp.path().join("bed_springs.parquet"))
        .unwrap();
    let read = mesogeo::geo_io::read_bed(tmp.path()).expect("bed read back");
    assert_eq!(read, bed.checkpoint);
    assert!(!read.springs.is_empty() || cfg.particles.friction_angle == 0.0);
    let now = std::time::Instant::now();
    let a = load(&cfg, bed, now, &mut no_progress(), &mut None).expect("poured run");
    let restored = restore_bed(&cfg, read, &mut no_progress(), &mut None).expect("restored");
    let b = load(&cfg, restored, now, &mut no_progress(), &mut None).expect("restored run");
    assert_eq!(a.snapshot.disks, b.snapshot.disks);
    assert_eq!(a.snapshot.contacts, b.snapshot.contacts);
    assert_eq!(a.snapshot.meta.steps, b.snapshot.meta.steps);
    assert_eq!(
        a.snapshot.meta.sim_time.to_bits(),
        b.snapshot.meta.sim_time.to_bits()
    );
    assert_eq!(a.history, b.history);
}

/// A frictional DEM bed carries tangential springs, and they come back bit for bit.
#[test]
fn a_frictional_dem_checkpoint_keeps_its_springs() {
    use mesogeo::geo_sim::backend;
    let text = common::scene_toml("springs", 3, 120, 0.1);
    let cfg = SceneConfig::from_toml_str(
        &text,
        "springs",
        &[
            "backend.kind=\"dem\"".into(),
            "particles.youngs_modulus=1e7".into(),
        ],
    )
    .unwrap();
    let cloud = mesogeo::geo_sim::generate::pour_cloud(&cfg, 3).unwrap();
    let mut a = backend::build(&cfg, &cloud, 3).unwrap();
    a.step(20_000);
    let c = a.checkpoint();
    assert!(c.springs.len() > 50, "{} springs", c.springs.len());
    let mut b = backend::restore(&cfg, &c).unwrap();
    a.step(3_000);
    b.step(3_000);
    assert_eq!(a.snapshot().disks, b.snapshot().disks);
    assert_eq!(a.snapshot().contacts, b.snapshot().contacts);
}
