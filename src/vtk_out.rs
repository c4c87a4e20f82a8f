//! The VTK files of a run folder (`run --vtk`, `export`): the state's disks and contacts,
//! the box, the footing, and for a footing run the deposited bed beside the loaded state
//! in a `run.pvd` collection (ParaView's time steps).

use std::path::Path;

use anyhow::{Context, Result};
use mesogeo::geo_core::{Contact, Disk, Footing};
use mesogeo::geo_io;
use mesogeo::geo_stress::ExtensiveStress;

use crate::exit::Writing;

/// One state: its disks, contacts and (if computed) stresses, in a box `width` m wide.
pub struct State<'a> {
    pub disks: &'a [Disk],
    pub contacts: &'a [Contact],
    pub stresses: Option<&'a [ExtensiveStress]>,
    pub width: f64,
    pub footing: Option<Footing>,
}

/// Writes `disks.vtp`, `contacts.vtp`, `box.vtp` and (with a footing) `footing.vtp`.
pub fn write_state(dir: &Path, s: &State) -> Result<()> {
    let w = || Writing(dir.display().to_string());
    geo_io::write_disks_vtp(&dir.join("disks.vtp"), s.disks, s.stresses).with_context(w)?;
    geo_io::write_contacts_vtp(&dir.join("contacts.vtp"), s.disks, s.contacts).with_context(w)?;
    // The walls drawn a little above the highest disk (or the footing's top).
    let top = s
        .disks
        .iter()
        .map(|d| d.z + d.radius)
        .chain(s.footing.iter().map(|f| f.bottom + f.height))
        .fold(0.0, f64::max);
    geo_io::write_box_vtp(&dir.join("box.vtp"), s.width, 1.1 * top.max(s.width * 0.1))
        .with_context(w)?;
    if let Some(f) = &s.footing {
        geo_io::write_footing_vtp(&dir.join("footing.vtp"), f).with_context(w)?;
    }
    Ok(())
}

/// A footing run's two states: the deposited bed (`bed_disks.vtp`, before the footing) and
/// the loaded state, with `run.pvd` listing them at their simulated times.
pub fn write_bed_series(dir: &Path, bed: &[Disk], bed_time: f64, final_time: f64) -> Result<()> {
    let w = || Writing(dir.display().to_string());
    geo_io::write_disks_vtp(&dir.join("bed_disks.vtp"), bed, None).with_context(w)?;
    geo_io::write_pvd(
        &dir.join("run.pvd"),
        &[(bed_time, "bed_disks.vtp"), (final_time, "disks.vtp")],
    )
    .with_context(w)?;
    Ok(())
}
