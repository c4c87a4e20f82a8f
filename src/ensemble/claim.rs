//! Claims on experiments: which process computes experiment i of an ensemble folder.
//!
//! A claim is an exclusive advisory lock (`flock`) on `parts/.eNNNNNN.lock`, held while a
//! process computes experiment i and released by the kernel when that process ends, killed
//! or not. So a process may run any experiment nobody holds, a temporary folder of
//! experiment i found by the holder of i's claim is provably abandoned (its writer is gone),
//! and two processes never compute the same experiment at once. Linux emulates `flock` on
//! NFS with byte-range locks (kernel 2.6.12 and later); Lustre needs its `flock` mount option.

use std::fs::{File, OpenOptions, TryLockError};
use std::path::{Path, PathBuf};

/// A held claim; dropping it removes the lock file, then releases the lock.
#[derive(Debug)]
pub struct Claim {
    path: PathBuf,
    _file: File,
}

/// The lock file of experiment `i` in the ensemble folder `dir`.
pub fn lock_path(dir: &Path, i: u64) -> PathBuf {
    dir.join("parts").join(format!(".e{i:06}.lock"))
}

/// Whether `file` is still the file at `path`: the previous holder unlinks its lock file
/// before it releases the lock, so a file opened just before that unlink is locked in vain.
fn still_at(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        path.exists()
    }
}

fn open(path: &Path) -> std::io::Result<File> {
    OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
}

impl Claim {
    /// Claims experiment `i` if no other process holds it (`None` if one does).
    pub fn try_take(dir: &Path, i: u64) -> std::io::Result<Option<Self>> {
        let path = lock_path(dir, i);
        loop {
            let file = open(&path)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => return Ok(None),
                Err(TryLockError::Error(e)) => return Err(e),
            }
            if still_at(&file, &path) {
                return Ok(Some(Self { path, _file: file }));
            }
        }
    }

    /// Claims experiment `i`, waiting for the process that holds it to finish or die.
    pub fn take(dir: &Path, i: u64) -> std::io::Result<Self> {
        let path = lock_path(dir, i);
        loop {
            let file = open(&path)?;
            file.lock()?;
            if still_at(&file, &path) {
                return Ok(Self { path, _file: file });
            }
        }
    }
}

impl Drop for Claim {
    fn drop(&mut self) {
        // Unlinked while still locked: whoever opened it meanwhile sees it gone and retries.
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The temporary folder experiment `i` is written in before its rename: one name, since
/// only the holder of `i`'s claim writes it (so whoever claims `i` finds an abandoned one
/// at this path, without listing `parts/`).
pub fn temporary_path(dir: &Path, i: u64) -> PathBuf {
    dir.join("parts").join(format!(".e{i:06}.tmp"))
}

/// The experiment a hidden entry of `parts/` belongs to: `.eNNNNNN.lock`, the temporary
/// folder `.eNNNNNN.tmp` and those of earlier versions, `.eNNNNNN.<pid>.tmp`.
pub fn experiment_of(name: &str) -> Option<u64> {
    let rest = name.strip_prefix(".e")?;
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    if digits.is_empty() || !rest[digits.len()..].starts_with('.') {
        return None;
    }
    digits.parse().ok()
}

/// Removes what killed processes left in `parts/`: the temporary folders (this version's
/// `.eNNNNNN.tmp` and earlier versions' `.eNNNNNN.<pid>.tmp`) and lock files of every
/// experiment nobody holds. Entries of experiments another live process holds stay.
/// `parts/` is listed once, whatever the number of abandoned experiments.
pub fn sweep_abandoned(dir: &Path) -> std::io::Result<usize> {
    // (experiment, path, a temporary folder), of every hidden entry.
    let mut hidden: Vec<(u64, PathBuf, bool)> = std::fs::read_dir(dir.join("parts"))?
        .filter_map(Result::ok)
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            experiment_of(&name).map(|i| (i, e.path(), name.ends_with(".tmp")))
        })
        .collect();
    hidden.sort_unstable_by_key(|h| h.0);
    let mut removed = 0;
    for same in hidden.chunk_by(|a, b| a.0 == b.0) {
        if let Some(_claim) = Claim::try_take(dir, same[0].0)? {
            for (_, path, _) in same.iter().filter(|h| h.2) {
                if std::fs::remove_dir_all(path).is_ok() {
                    removed += 1;
                }
            }
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_hidden_entries() {
        assert_eq!(experiment_of(".e000012.lock"), Some(12));
        assert_eq!(experiment_of(".e000012.4711.tmp"), Some(12));
        assert_eq!(experiment_of(".e000012.tmp"), Some(12));
        assert_eq!(experiment_of(".e1234567.lock"), Some(1_234_567));
        assert_eq!(experiment_of(".e.lock"), None);
        assert_eq!(experiment_of(".eabc.lock"), None);
        assert_eq!(experiment_of("e000012"), None);
        assert_eq!(experiment_of(".e12"), None);
    }

    #[test]
    fn a_claim_excludes_others_until_dropped() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(tmp.path().join("parts")).unwrap();
        let a = Claim::try_take(tmp.path(), 3).unwrap().expect("free");
        // A second open file description, as another process has: refused.
        assert!(Claim::try_take(tmp.path(), 3).unwrap().is_none());
        assert!(Claim::try_take(tmp.path(), 4).unwrap().is_some());
        drop(a);
        assert!(!lock_path(tmp.path(), 3).exists(), "lock file removed");
        assert!(Claim::try_take(tmp.path(), 3).unwrap().is_some());
    }

    #[test]
    fn a_waiting_claim_gets_the_experiment_when_the_holder_lets_go() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(tmp.path().join("parts")).unwrap();
        let held = Claim::try_take(tmp.path(), 1).unwrap().expect("free");
        let dir = tmp.path().to_path_buf();
        let waiter = std::thread::spawn(move || Claim::take(&dir, 1).map(|_| ()));
        std::thread::sleep(std::time::Duration::from_millis(100));
        assert!(!waiter.is_finished(), "took a held claim");
        drop(held);
        waiter.join().unwrap().unwrap();
    }

    #[test]
    fn the_sweep_leaves_held_experiments_alone() {
        let tmp = tempfile::tempdir().unwrap();
        let parts = tmp.path().join("parts");
        for t in [".e000001.11.tmp", ".e000002.12.tmp", ".e000003.tmp"] {
            std::fs::create_dir_all(parts.join(t)).unwrap();
        }
        std::fs::write(parts.join(".e000005.lock"), "").unwrap();
        let held = Claim::try_take(tmp.path(), 2).unwrap().expect("free");
        assert_eq!(sweep_abandoned(tmp.path()).unwrap(), 2);
        assert!(!parts.join(".e000001.11.tmp").exists());
        assert!(!parts.join(".e000003.tmp").exists());
        assert!(parts.join(".e000002.12.tmp").exists());
        assert!(!parts.join(".e000005.lock").exists());
        drop(held);
    }
}
