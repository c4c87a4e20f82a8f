//! VTK output read back by VTK's own Python reader (vtkXMLPolyDataReader), an independent
//! implementation. `.ci/run` installs the `vtk` wheel; outside CI the test is skipped with a
//! message when it is missing.

mod common;

use std::process::Command;

use polars::prelude::*;

/// The test scene: 60 disks in a 0.1 m box.
fn scene_text() -> String {
    common::scene_toml("vtk", 1, 60, 0.1)
}

const CHECK: &str = r#"
import sys, vtk
def read(p):
    r = vtk.vtkXMLPolyDataReader(); r.SetFileName(p); r.Update()
    assert r.GetErrorCode() == 0, p
    return r.GetOutput()
d = read(sys.argv[1]); c = read(sys.argv[2])
n, m = int(sys.argv[3]), int(sys.argv[4])
assert d.GetNumberOfPoints() == n and d.GetNumberOfCells() == n, (d.GetNumberOfPoints(), n)
rad = d.GetPointData().GetArray("radius")
assert rad is not None and rad.GetNumberOfTuples() == n
lo, hi = rad.GetRange()
assert 0.00475 - 1e-12 <= lo and hi <= 0.00525 + 1e-12, (lo, hi)
st = d.GetPointData().GetArray("stress")
assert st is not None and st.GetNumberOfComponents() == 4 and st.GetNumberOfTuples() == n
assert c.GetNumberOfCells() == m, (c.GetNumberOfCells(), m)
f = c.GetCellData().GetArray("force")
assert f is not None and f.GetNumberOfTuples() == m and f.GetRange()[0] >= 0
j = c.GetCellData().GetArray("j")
assert j.GetRange()[0] >= -3
print("ok")
"#;

fn has_vtk() -> bool {
    Command::new("python3")
        .args(["-c", "import vtk"])
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn vtk_files_read_back_in_vtk() {
    if !has_vtk() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have Python's vtk (.ci/run installs it)"
        );
        eprintln!("skipped: python3 -c 'import vtk' failed (pip install vtk)");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("s.toml");
    std::fs::write(&scene, scene_text()).unwrap();
    let out = tmp.path().join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_mesogeo"))
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .arg("--vtk")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let contacts = ParquetReader::new(std::fs::File::open(out.join("contacts.parquet")).unwrap())
        .finish()
        .unwrap()
        .height();
    let check = |dir: &std::path::Path| {
        let o = Command::new("python3")
            .args(["-c", CHECK])
            .arg(dir.join("disks.vtp"))
            .arg(dir.join("contacts.vtp"))
            .arg("60")
            .arg(contacts.to_string())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    };
    check(&out);
    // export rebuilds the same files from the Parquet tables.
    let first = std::fs::read(out.join("contacts.vtp")).unwrap();
    std::fs::remove_file(out.join("disks.vtp")).unwrap();
    std::fs::remove_file(out.join("contacts.vtp")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_mesogeo"))
        .arg("export")
        .arg(&out)
        .arg("--vtk")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check(&out);
    assert_eq!(std::fs::read(out.join("contacts.vtp")).unwrap(), first);
}
