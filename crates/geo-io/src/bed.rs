//! `bed.parquet` and `bed_springs.parquet`: a deposited packing's checkpoint, written beside
//! the run's other tables and read back by `--from`. Parquet keeps every f64 bit for bit,
//! which a DEM continuation needs.

use std::path::Path;

use geo_core::schema::{bed, bed_springs};
use geo_core::{Checkpoint, Spring, WallSpring};
use polars::prelude::*;

use crate::IoError;
use crate::frames::{col, disk_columns, frame};
use crate::read::{column_f64, column_str, column_u64, disks_of};
use crate::write::read_parquet;

/// The four wall-state columns (us, fn, ft, overlap) of each boundary, in `WallSpring` order.
const WALLS: [[&str; 4]; 4] = [
    [
        bed::FLOOR_US,
        bed::FLOOR_FN,
        bed::FLOOR_FT,
        bed::FLOOR_OVERLAP,
    ],
    [bed::LEFT_US, bed::LEFT_FN, bed::LEFT_FT, bed::LEFT_OVERLAP],
    [
        bed::RIGHT_US,
        bed::RIGHT_FN,
        bed::RIGHT_FT,
        bed::RIGHT_OVERLAP,
    ],
    [
        bed::FOOTING_US,
        bed::FOOTING_FN,
        bed::FOOTING_FT,
        bed::FOOTING_OVERLAP,
    ],
];

fn wall_value(w: &WallSpring, k: usize) -> f64 {
    [w.us, w.fn_, w.ft, w.overlap][k]
}

/// The two frames of a checkpoint. A backend without wall states (rapier) writes zeros
/// there, and its `backend` column tells the reader to ignore them.
pub fn bed_frames(c: &Checkpoint) -> Result<(DataFrame, DataFrame), IoError> {
    let n = c.disks.len();
    let mut cols = vec![col(bed::SLOT, (0..n as u32).collect::<Vec<u32>>())];
    // Named as particles.parquet's: `frame` refuses any drift from bed.parquet's schema.
    cols.extend(disk_columns(&c.disks));
    for (b, names) in WALLS.iter().enumerate() {
        for (k, name) in names.iter().enumerate() {
            let v: Vec<f64> = (0..n)
                .map(|i| c.walls.get(i).map_or(0.0, |w| wall_value(&w[b], k)))
                .collect();
            cols.push(col(name, v));
        }
    }
    cols.extend([
        col(
            bed::TOUCHING,
            (0..n)
                .map(|i| c.touching.get(i).map_or(0, |&t| u32::from(t)))
                .collect::<Vec<u32>>(),
        ),
        col(bed::BACKEND, vec![c.backend.as_str(); n]),
        col(bed::SEED, vec![c.seed; n]),
        col(bed::STEPS, vec![c.steps; n]),
        col(bed::SIM_TIME, vec![c.sim_time; n]),
        col(bed::DT, vec![c.dt; n]),
        col(bed::LIST_BUILDS, vec![c.list_builds; n]),
    ]);
    let disks = frame(&bed::TABLE, n, cols)?;
    let s = &c.springs;
    let springs = frame(
        &bed_springs::TABLE,
        s.len(),
        vec![
            col(bed_springs::I, s.iter().map(|s| s.i).collect::<Vec<u32>>()),
            col(bed_springs::J, s.iter().map(|s| s.j).collect::<Vec<u32>>()),
            col(
                bed_springs::US,
                s.iter().map(|s| s.us).collect::<Vec<f64>>(),
            ),
        ],
    )?;
    Ok((disks, springs))
}

/// The checkpoint stored in run folder `dir` (`bed.parquet`, `bed_springs.parquet`).
pub fn read_bed(dir: &Path) -> Result<Checkpoint, IoError> {
    let bp = dir.join("bed.parquet");
    let df = read_parquet(&bp)?;
    let bad = |m: String| IoError::Column {
        path: bp.display().to_string(),
        message: m,
    };
    let n = df.height();
    if n == 0 {
        return Err(bad("no disks".into()));
    }
    let f = |name: &str| column_f64(&df, name, &bp);
    let u = |name: &str| column_u64(&df, name, &bp);
    let slot = u(bed::SLOT)?;
    if slot.iter().enumerate().any(|(k, &s)| s != k as u64) {
        return Err(bad("slots are not 0..N in order".into()));
    }
    let disks = disks_of(&df, &bp)?;
    if let Some(k) = disks
        .iter()
        .position(|d| !(d.x.is_finite() && d.z.is_finite() && d.radius > 0.0 && d.mass > 0.0))
    {
        return Err(bad(format!(
            "row {k}: a disk needs a finite centre and a positive radius and mass"
        )));
    }
    let one = |v: Vec<u64>, name: &str| -> Result<u64, IoError> {
        if v.iter().any(|&x| x != v[0]) {
            return Err(bad(format!("column {name:?} differs between rows")));
        }
        Ok(v[0])
    };
    let backend = column_str(&df, bed::BACKEND, &bp)?;
    let backend = backend[0].clone();
    let (sim_time, dt) = (f(bed::SIM_TIME)?[0], f(bed::DT)?[0]);
    let (walls, touching, springs) = if backend == "dem" {
        let cols: Vec<Vec<Vec<f64>>> = WALLS
            .iter()
            .map(|names| names.iter().map(|c| f(c)).collect())
            .collect::<Result<_, _>>()?;
        let walls = (0..n)
            .map(|i| {
                std::array::from_fn(|b| WallSpring {
                    us: cols[b][0][i],
                    fn_: cols[b][1][i],
                    ft: cols[b][2][i],
                    overlap: cols[b][3][i],
                })
            })
            .collect();
        let touching = u(bed::TOUCHING)?
            .into_iter()
            .enumerate()
            .map(|(k, t)| u8::try_from(t).map_err(|_| bad(format!("touching {t} at row {k}"))))
            .collect::<Result<_, _>>()?;
        (walls, touching, read_springs(dir, n)?)
    } else {
        (Vec::new(), Vec::new(), Vec::new())
    };
    Ok(Checkpoint {
        backend,
        seed: one(u(bed::SEED)?, bed::SEED)?,
        steps: one(u(bed::STEPS)?, bed::STEPS)?,
        sim_time,
        dt,
        list_builds: one(u(bed::LIST_BUILDS)?, bed::LIST_BUILDS)?,
        disks,
        walls,
        touching,
        springs,
    })
}

fn read_springs(dir: &Path, n: usize) -> Result<Vec<Spring>, IoError> {
    let sp = dir.join("bed_springs.parquet");
    let df = read_parquet(&sp)?;
    let (i, j) = (
        column_u64(&df, bed_springs::I, &sp)?,
        column_u64(&df, bed_springs::J, &sp)?,
    );
    let us = column_f64(&df, bed_springs::US, &sp)?;
    (0..i.len())
        .map(|k| {
            if i[k] >= j[k] || j[k] >= n as u64 {
                return Err(IoError::Column {
                    path: sp.display().to_string(),
                    message: format!("row {k}: slots {} and {} (allowed i < j < {n})", i[k], j[k]),
                });
            }
            Ok(Spring {
                i: i[k] as u32,
                j: j[k] as u32,
                us: us[k],
            })
        })
        .collect()
}
