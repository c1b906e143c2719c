//! One run per output folder: `DIR/.crowdfit.lock` holds the writing process's id while
//! a folder-level job (`preprocess`, `tune`, the matrix, the demo) writes into `DIR`, so
//! two runs never mix their artifacts. A lock whose process is gone (a killed run) is
//! taken over.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// Holds a folder's lock until dropped. Taken again by the process that holds it (a job
/// inside a job), it is shared and released by the outer holder only.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    owned: bool,
}

/// The lock file of `dir`.
pub fn lock_path(dir: &Path) -> PathBuf {
    dir.join(".crowdfit.lock")
}

impl DirLock {
    /// Takes `dir`'s lock (the folder must exist).
    pub fn acquire(dir: &Path) -> Result<Self> {
        let path = lock_path(dir);
        let me = std::process::id();
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    f.write_all(me.to_string().as_bytes())
                        .map_err(|e| Error::io("writing", &path, e))?;
                    return Ok(Self { path, owned: true });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path)
                        .ok()
                        .and_then(|s| s.trim().parse::<u32>().ok());
                    match holder {
                        Some(pid) if pid == me => return Ok(Self { path, owned: false }),
                        Some(pid) if crowdfit_artifact::process_alive(pid) => {
                            return Err(Error::input(
                                dir,
                                format!(
                                    "another crowdfit run (process {pid}) is writing this folder; \
                                     wait for it, or remove {} if no run is",
                                    path.display()
                                ),
                            ));
                        }
                        // A killed run's lock (or one being written this instant): take over.
                        _ => {
                            let _ = std::fs::remove_file(&path);
                        }
                    }
                }
                Err(e) => return Err(Error::io("creating", &path, e)),
            }
        }
        Err(Error::input(
            dir,
            format!("could not take the lock {}", path.display()),
        ))
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        if self.owned {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}
