//! The output lock: an OS advisory lock (`fs4`, `flock` on Unix) on `OUT.lock`, held by the one
//! process that writes a dataset for the whole run, so a second writer is refused at once.
//!
//! The holder writes its pid into the lock file, which a refused writer quotes. The file is
//! removed by the holder (while still locked) when the run ends; a kill leaves it behind, but
//! the OS releases the lock with the process, so a stale file never blocks the next run.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use fs4::{FileExt, TryLockError};

use crate::sweep::manifest::with_suffix;
use crate::sweep::SweepError;

/// Where the lock of dataset `out` lives: `OUT.lock`.
pub fn lock_path(out: &Path) -> PathBuf {
    with_suffix(out, ".lock")
}

/// The exclusive lock on a dataset's output, released (and its file removed) on drop.
#[derive(Debug)]
pub struct OutputLock {
    out: PathBuf,
    path: PathBuf,
    file: File,
}

impl OutputLock {
    /// Takes the lock of dataset `out` without waiting: [`SweepError::Locked`] (naming the
    /// holder's pid) when another process holds it, [`SweepError::Output`] when the lock file
    /// cannot be created (folder missing or not writable).
    pub fn acquire(out: &Path) -> Result<OutputLock, SweepError> {
        let path = lock_path(out);
        let cannot = |e: std::io::Error| SweepError::Output {
            path: path.clone(),
            message: format!("cannot create the lock file beside the output ({e}); is the folder writable?"),
        };
        // A holder removes the file when it finishes: whoever locked a file that is no longer
        // the one at `path` must try again on the new one.
        for _ in 0..100 {
            let file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(cannot)?;
            match FileExt::try_lock(&file) {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    return Err(SweepError::Locked {
                        path: path.clone(),
                        holder: holder_of(&path),
                    })
                }
                Err(TryLockError::Error(e)) => return Err(cannot(e)),
            }
            if same_file(&file, &path) {
                let mut lock = OutputLock { out: out.to_path_buf(), path: path.clone(), file };
                lock.write_pid().map_err(cannot)?;
                return Ok(lock);
            }
        }
        Err(SweepError::Locked {
            path: path.clone(),
            holder: holder_of(&path),
        })
    }

    /// The dataset this lock is for.
    pub fn out(&self) -> &Path {
        &self.out
    }

    fn write_pid(&mut self) -> std::io::Result<()> {
        self.file.set_len(0)?;
        self.file.rewind()?;
        writeln!(self.file, "{}", std::process::id())?;
        self.file.sync_all()
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Best effort: a lock file left behind is harmless (the lock dies with the handle).
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Whether the locked handle is still the file at `path` (not one a finishing holder removed).
fn same_file(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(held), Ok(named)) => held.dev() == named.dev() && held.ino() == named.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        path.exists()
    }
}

/// The holder's pid as its lock file says. It may still be writing it over the pid of a killed
/// earlier holder: a pid that names no running process is read again a moment later.
fn holder_of(path: &Path) -> String {
    for _ in 0..50 {
        let mut text = String::new();
        if let Ok(mut file) = File::open(path) {
            if file.read_to_string(&mut text).is_ok() {
                if let Ok(pid) = text.trim().parse::<u32>() {
                    if running(pid) {
                        return format!("pid {pid}");
                    }
                }
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    "a process whose pid is not recorded".to_string()
}

/// Whether `pid` names a running process (always assumed where `/proc` cannot tell).
fn running(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}
