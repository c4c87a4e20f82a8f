//! Reading a run folder back into plain structs (for `mesogeo export`).

use std::path::Path;

use geo_core::{Contact, Disk, Partner};
use geo_stress::ExtensiveStress;
use polars::prelude::*;

use crate::IoError;
use crate::write::read_parquet;

fn bad(path: &Path, message: String) -> IoError {
    IoError::Column {
        path: path.display().to_string(),
        message,
    }
}

/// Column `name` of `df` (read from `path`); missing, an error naming the file and listing
/// the columns there are.
fn lookup<'a>(df: &'a DataFrame, name: &str, path: &Path) -> Result<&'a Column, IoError> {
    df.column(name).map_err(|_| {
        let names: Vec<String> = df
            .get_column_names()
            .iter()
            .map(|s| s.to_string())
            .collect();
        bad(
            path,
            format!("no column {name:?} (columns: {})", names.join(", ")),
        )
    })
}

/// The values of column `name`, a null an error naming its row.
fn without_nulls<T>(
    values: impl Iterator<Item = Option<T>>,
    name: &str,
    path: &Path,
) -> Result<Vec<T>, IoError> {
    values
        .enumerate()
        .map(|(k, v)| v.ok_or_else(|| bad(path, format!("column {name:?} has a null at row {k}"))))
        .collect()
}

/// Column `name` of `df` (read from `path`) as f64 values; a missing column (the error lists
/// the columns there are), a non-numeric one or a null is an error naming the file.
pub fn column_f64(df: &DataFrame, name: &str, path: &Path) -> Result<Vec<f64>, IoError> {
    let c = lookup(df, name, path)?
        .cast(&DataType::Float64)
        .map_err(|e| bad(path, format!("column {name:?}: {e}")))?;
    let ca = c
        .f64()
        .map_err(|e| bad(path, format!("column {name:?}: {e}")))?;
    without_nulls(ca.iter(), name, path)
}

/// Column `name` of `df` (read from `path`) as unsigned integers, exactly (seeds pass
/// 2^53, which f64 would round); a missing, non-integer or negative column, or a null, is
/// an error naming the file.
pub fn column_u64(df: &DataFrame, name: &str, path: &Path) -> Result<Vec<u64>, IoError> {
    let c = lookup(df, name, path)?;
    if !c.dtype().is_integer() {
        return Err(bad(
            path,
            format!("column {name:?} is {}, not an integer", c.dtype()),
        ));
    }
    let c = c
        .strict_cast(&DataType::UInt64)
        .map_err(|e| bad(path, format!("column {name:?}: {e}")))?;
    let ca = c
        .u64()
        .map_err(|e| bad(path, format!("column {name:?}: {e}")))?;
    without_nulls(ca.iter(), name, path)
}

/// Column `name` of `df` (read from `path`) as text, nulls as "": a missing or non-text
/// column is an error naming the file.
pub fn column_str(df: &DataFrame, name: &str, path: &Path) -> Result<Vec<String>, IoError> {
    let ca = lookup(df, name, path)?
        .str()
        .map_err(|e| bad(path, format!("column {name:?}: {e}")))?;
    Ok(ca.iter().map(|v| v.unwrap_or("").to_string()).collect())
}

/// The disks of a table with the columns of `particles.parquet` (`id`, `x`, `z`, `radius`,
/// `mass`, `vx`, `vz`, `omega`; `bed.parquet` has them too), in row order.
pub(crate) fn disks_of(df: &DataFrame, path: &Path) -> Result<Vec<Disk>, IoError> {
    use geo_core::schema::particles as p;
    let f = |n: &str| column_f64(df, n, path);
    let id = column_u64(df, p::ID, path)?;
    let (x, z, r, m) = (f(p::X)?, f(p::Z)?, f(p::RADIUS)?, f(p::MASS)?);
    let (vx, vz, w) = (f(p::VX)?, f(p::VZ)?, f(p::OMEGA)?);
    (0..id.len())
        .map(|k| {
            Ok(Disk {
                id: u32::try_from(id[k])
                    .map_err(|_| bad(path, format!("id {} at row {k}", id[k])))?,
                x: x[k],
                z: z[k],
                radius: r[k],
                mass: m[k],
                vx: vx[k],
                vz: vz[k],
                omega: w[k],
            })
        })
        .collect()
}

/// The disks, contacts and (when `stress.parquet` exists) stresses of a `mesogeo run` folder.
#[allow(clippy::type_complexity)]
pub fn read_run(
    dir: &Path,
) -> Result<(Vec<Disk>, Vec<Contact>, Option<Vec<ExtensiveStress>>), IoError> {
    let pp = dir.join("particles.parquet");
    let disks = disks_of(&read_parquet(&pp)?, &pp)?;
    let cp = dir.join("contacts.parquet");
    let c = read_parquet(&cp)?;
    let g = |n: &str| column_f64(&c, n, &cp);
    let (ci, cj, px, pz, nx, nz, fnv, ft, ov) = (
        g("i")?,
        g("j")?,
        g("px")?,
        g("pz")?,
        g("nx")?,
        g("nz")?,
        g("fn")?,
        g("ft")?,
        g("overlap")?,
    );
    let mut contacts = Vec::with_capacity(ci.len());
    for k in 0..ci.len() {
        let j = Partner::from_code(cj[k] as i64).ok_or_else(|| IoError::Parquet {
            path: cp.display().to_string(),
            message: format!("row {k}: j = {} is no disk id nor boundary code", cj[k]),
        })?;
        contacts.push(Contact {
            i: ci[k] as u32,
            j,
            px: px[k],
            pz: pz[k],
            nx: nx[k],
            nz: nz[k],
            fn_: fnv[k],
            ft: ft[k],
            overlap: ov[k],
        });
    }
    let sp = dir.join("stress.parquet");
    let stresses = if sp.exists() {
        let s = read_parquet(&sp)?;
        let h = |n: &str| column_f64(&s, n, &sp);
        let (a, b, cc, d) = (h("sxx")?, h("szz")?, h("sxz")?, h("szx")?);
        Some(
            (0..a.len())
                .map(|k| ExtensiveStress {
                    sxx: a[k],
                    szz: b[k],
                    sxz: cc[k],
                    szx: d[k],
                })
                .collect(),
        )
    } else {
        None
    };
    Ok((disks, contacts, stresses))
}
