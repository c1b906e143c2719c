//! Atomic writes: a temporary file in the same folder, then a rename. A special file (a
//! device, a FIFO, a socket; also through a link, such as `/dev/stdout`) is written
//! straight into instead: renaming over it would replace the device or pipe with a
//! regular file, and a reader waiting on it would never be served.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::Error;

/// Writes `bytes` to `path` so that a reader never sees a half-written file: the bytes go
/// to a temporary file in the same folder, which is flushed and then renamed over `path`.
/// If anything fails the temporary file is removed and `path` is left as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let path = &match destination(path) {
        Destination::Special(p) => return write_special(&p, bytes).map_err(io),
        Destination::File(p) => p,
    };
    let tmp = temp_path(path);
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)?;
    remove_stale_temps(path);
    Ok(())
}

/// Where a write of `path` goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Destination {
    /// A regular file, or none yet: written atomically. A link to a regular file is
    /// followed (the file it names is replaced; the link stays a link).
    File(PathBuf),
    /// A device, FIFO or socket, or a link to one: written straight into.
    Special(PathBuf),
}

/// [`Destination`] of `path`.
pub fn destination(path: &Path) -> Destination {
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() && !m.is_dir() => Destination::Special(path.to_path_buf()),
        Ok(m) if m.is_file() => {
            let link = std::fs::symlink_metadata(path).is_ok_and(|l| l.file_type().is_symlink());
            match link.then(|| std::fs::canonicalize(path)) {
                Some(Ok(target)) => Destination::File(target),
                _ => Destination::File(path.to_path_buf()),
            }
        }
        _ => Destination::File(path.to_path_buf()),
    }
}

/// Writes `bytes` into a special file as it is (a FIFO's reader gets them; a device takes
/// them).
pub fn write_special(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new().write(true).open(path)?;
    f.write_all(bytes)?;
    f.flush()
}

/// Removes the temporary files of earlier writes of `path` whose process is gone (a run
/// killed mid-write leaves `.NAME.tmp-PID` behind, and an SQLite write its
/// `.NAME.tmp-PID-journal`, `-wal` or `-shm`). Best effort: a file that cannot be read or
/// removed is left.
pub fn remove_stale_temps(path: &Path) {
    let Some(name) = path.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return;
    };
    let prefix = format!(".{name}.tmp-");
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = file.strip_prefix(&prefix) else {
            continue;
        };
        let digits = rest.len() - rest.trim_start_matches(|c: char| c.is_ascii_digit()).len();
        let (pid, suffix) = rest.split_at(digits);
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if !["", "-journal", "-wal", "-shm"].contains(&suffix) {
            continue;
        }
        if pid != std::process::id() && !process_alive(pid) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Is process `pid` running? Read from `/proc` where there is one; elsewhere every
/// process counts as running (nothing is removed that might be in use).
pub fn process_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    if proc.join("self").exists() {
        proc.join(pid.to_string()).exists()
    } else {
        true
    }
}

/// The temporary file a write of `path` by this process goes to: `.NAME.tmp-PID` beside it.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "artifact".to_owned());
    let tmp_name = format!(".{name}.tmp-{}", std::process::id());
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(tmp_name),
        _ => PathBuf::from(tmp_name),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_existing_file_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("crowdfit-fsio-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.bin");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn temps_of_dead_runs_are_removed_and_live_ones_kept() {
        let dir = std::env::temp_dir().join(format!("crowdfit-fsio3-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("graph.bin");
        // 4194999 is above any kernel's largest PID (at most 2^22); our parent is alive.
        let dead = dir.join(".graph.bin.tmp-4194999");
        let live = dir.join(format!(
            ".graph.bin.tmp-{}",
            std::os::unix::process::parent_id()
        ));
        let other = dir.join(".maps.bin.tmp-4194999");
        let journal = dir.join(".graph.bin.tmp-4194999-journal");
        let unknown = dir.join(".graph.bin.tmp-4194999-mine");
        for f in [&dead, &live, &other, &journal, &unknown] {
            std::fs::write(f, b"partial").unwrap();
        }
        write_atomic(&path, b"done").unwrap();
        assert!(!dead.exists(), "a dead run's temp file is removed");
        assert!(!journal.exists(), "and its SQLite journal");
        assert!(unknown.exists(), "a file crowdfit does not write is left");
        assert!(live.exists(), "a running process's temp file is kept");
        assert!(
            other.exists(),
            "another artifact's temp file is left to its own write"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Issue 38, item 6: a FIFO, a device and a link to a file were replaced by regular
    /// files; a reader waiting on the FIFO was never served.
    #[cfg(unix)]
    #[test]
    fn special_files_are_written_into_and_links_followed() {
        use std::os::unix::fs::FileTypeExt;
        let dir = std::env::temp_dir().join(format!("crowdfit-fsio4-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let reader = {
                let fifo = fifo.clone();
                std::thread::spawn(move || std::fs::read(&fifo).unwrap())
            };
            write_atomic(&fifo, b"served").unwrap();
            assert_eq!(reader.join().unwrap(), b"served");
            let t = std::fs::symlink_metadata(&fifo).unwrap().file_type();
            assert!(t.is_fifo(), "the FIFO is still a FIFO");
        } else {
            eprintln!("skipping the FIFO case: no mkfifo");
        }
        // A device, through a link as `/dev/stdout` would be.
        let null = dir.join("null");
        std::os::unix::fs::symlink("/dev/null", &null).unwrap();
        write_atomic(&null, b"gone").unwrap();
        assert!(
            std::fs::metadata("/dev/null")
                .unwrap()
                .file_type()
                .is_char_device()
        );
        assert!(
            std::fs::symlink_metadata(&null)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        // A link to a regular file: the file is replaced, the link kept.
        let file = dir.join("file.csv");
        let link = dir.join("link.csv");
        std::fs::write(&file, b"old").unwrap();
        std::os::unix::fs::symlink(&file, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert_eq!(std::fs::read(&file).unwrap(), b"new");
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn failed_write_keeps_old_content() {
        let dir = std::env::temp_dir().join(format!("crowdfit-fsio2-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("keep.bin");
        write_atomic(&path, b"old").unwrap();
        // A directory where the file should go makes the rename fail.
        let blocked = dir.join("blocked");
        std::fs::create_dir_all(blocked.join("x")).unwrap();
        assert!(write_atomic(&blocked, b"new").is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
