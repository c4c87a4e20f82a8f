//! VTK XML PolyData (`.vtp`) files for ParaView: the disks as points (radius, velocity and
//! extensive stress as point data) and the contact network as lines (forces as cell data).
//!
//! ParaView's screen plane is x-y, so the project's (x, z) is written as VTK (x, y = z, 0):
//! up on the screen is up in the box. Render the disks with the "Point Gaussian" or glyph
//! filter scaled by `radius`.

use std::fmt::Write as _;
use std::path::Path;

use geo_core::{Contact, Disk, Partner};
use geo_stress::ExtensiveStress;

use crate::IoError;
use crate::write::write_text_atomic;

fn array(
    out: &mut String,
    name: &str,
    ty: &str,
    comps: usize,
    values: impl Iterator<Item = String>,
) {
    let _ = writeln!(
        out,
        "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">"
    );
    let mut line = String::from("         ");
    for (k, v) in values.enumerate() {
        line.push(' ');
        line.push_str(&v);
        if k % 12 == 11 {
            out.push_str(&line);
            out.push('\n');
            line = String::from("         ");
        }
    }
    out.push_str(&line);
    out.push_str("\n        </DataArray>\n");
}

fn header(n_points: usize, n_verts: usize, n_lines: usize) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n    <Piece NumberOfPoints=\"{n_points}\" NumberOfVerts=\"{n_verts}\" NumberOfLines=\"{n_lines}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
    )
}

const FOOTER: &str = "    </Piece>\n  </PolyData>\n</VTKFile>\n";

/// The disks: one vertex each; point data `id`, `radius` (m), `velocity` (m/s, 3 comps),
/// `omega` (rad/s), `stress` (extensive sxx, szz, sxz, szx, J/m) when given.
pub fn write_disks_vtp(
    path: &Path,
    disks: &[Disk],
    stresses: Option<&[ExtensiveStress]>,
) -> Result<(), IoError> {
    let n = disks.len();
    let mut s = header(n, n, 0);
    s.push_str("      <PointData Scalars=\"radius\">\n");
    array(
        &mut s,
        "id",
        "Int64",
        1,
        disks.iter().map(|d| d.id.to_string()),
    );
    array(
        &mut s,
        "radius",
        "Float64",
        1,
        disks.iter().map(|d| format!("{:e}", d.radius)),
    );
    array(
        &mut s,
        "velocity",
        "Float64",
        3,
        disks.iter().map(|d| format!("{:e} {:e} 0", d.vx, d.vz)),
    );
    array(
        &mut s,
        "omega",
        "Float64",
        1,
        disks.iter().map(|d| format!("{:e}", d.omega)),
    );
    if let Some(st) = stresses {
        array(
            &mut s,
            "stress",
            "Float64",
            4,
            st.iter()
                .map(|t| format!("{:e} {:e} {:e} {:e}", t.sxx, t.szz, t.sxz, t.szx)),
        );
    }
    s.push_str("      </PointData>\n      <Points>\n");
    array(
        &mut s,
        "Points",
        "Float64",
        3,
        disks.iter().map(|d| format!("{:e} {:e} 0", d.x, d.z)),
    );
    s.push_str("      </Points>\n      <Verts>\n");
    array(
        &mut s,
        "connectivity",
        "Int64",
        1,
        (0..n).map(|k| k.to_string()),
    );
    array(
        &mut s,
        "offsets",
        "Int64",
        1,
        (1..=n).map(|k| k.to_string()),
    );
    s.push_str("      </Verts>\n");
    s.push_str(FOOTER);
    write_text_atomic(path, &s)
}

/// The contact network: a line from each disk centre to its partner's centre (to the
/// contact point for a wall, floor or footing); cell data `i`, `j` (DESIGN codes), `fn`,
/// `ft`, `force` (magnitude, N/m) and `overlap` (m).
pub fn write_contacts_vtp(
    path: &Path,
    disks: &[Disk],
    contacts: &[Contact],
) -> Result<(), IoError> {
    let n = disks.len();
    // Points: the disk centres, then one point per boundary contact.
    let mut extra = Vec::new();
    let mut conn = Vec::with_capacity(2 * contacts.len());
    for c in contacts {
        conn.push(c.i as usize);
        match c.j {
            Partner::Disk(j) => conn.push(j as usize),
            Partner::Boundary(_) => {
                conn.push(n + extra.len());
                extra.push((c.px, c.pz));
            }
        }
    }
    let mut s = header(n + extra.len(), 0, contacts.len());
    s.push_str("      <CellData Scalars=\"force\">\n");
    array(
        &mut s,
        "i",
        "Int64",
        1,
        contacts.iter().map(|c| c.i.to_string()),
    );
    array(
        &mut s,
        "j",
        "Int64",
        1,
        contacts.iter().map(|c| c.j.code().to_string()),
    );
    array(
        &mut s,
        "fn",
        "Float64",
        1,
        contacts.iter().map(|c| format!("{:e}", c.fn_)),
    );
    array(
        &mut s,
        "ft",
        "Float64",
        1,
        contacts.iter().map(|c| format!("{:e}", c.ft)),
    );
    array(
        &mut s,
        "force",
        "Float64",
        1,
        contacts
            .iter()
            .map(|c| format!("{:e}", c.force_magnitude())),
    );
    array(
        &mut s,
        "overlap",
        "Float64",
        1,
        contacts.iter().map(|c| format!("{:e}", c.overlap)),
    );
    s.push_str("      </CellData>\n      <Points>\n");
    array(
        &mut s,
        "Points",
        "Float64",
        3,
        disks
            .iter()
            .map(|d| format!("{:e} {:e} 0", d.x, d.z))
            .chain(extra.iter().map(|(x, z)| format!("{x:e} {z:e} 0"))),
    );
    s.push_str("      </Points>\n      <Lines>\n");
    array(
        &mut s,
        "connectivity",
        "Int64",
        1,
        conn.iter().map(|k| k.to_string()),
    );
    array(
        &mut s,
        "offsets",
        "Int64",
        1,
        (1..=contacts.len()).map(|k| (2 * k).to_string()),
    );
    s.push_str("      </Lines>\n");
    s.push_str(FOOTER);
    write_text_atomic(path, &s)
}
