//! Writing that never leaves a half-written file or folder under its final name: write to a
//! temporary sibling, flush to disk, then rename (a rename within one file system is atomic).

use anyhow::{Context, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The temporary sibling used for `path`: same folder, so the final rename stays on one
/// file system; the pid keeps two writers apart.
pub fn temp_sibling(path: &Path, tag: &str) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{tag}-{}", std::process::id()))
}

/// Removes temporary siblings of `path` with this tag left by earlier, interrupted writers.
pub fn remove_stale_siblings(path: &Path, tag: &str) {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let prefix = format!(".{name}.{tag}-");
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if let Ok(entries) = fs::read_dir(dir) {
        for e in entries.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                let _ = fs::remove_dir_all(e.path());
            }
        }
    }
}

/// Writes `bytes` to `path` atomically (temp file, fsync, rename).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).with_context(|| format!("cannot create folder {}", dir.display()))?;
    }
    let tmp = temp_sibling(path, "tmp");
    let result = (|| -> Result<()> {
        let mut f = fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        f.write_all(bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
        f.sync_all().with_context(|| format!("cannot flush {}", tmp.display()))?;
        fs::rename(&tmp, path).with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Moves a fully built folder `tmp` to `dest`. An existing `dest` is replaced only with
/// `replace`; it is moved aside first and removed after the new one is in place.
pub fn commit_dir(tmp: &Path, dest: &Path, replace: bool) -> Result<()> {
    if dest.exists() {
        if !replace {
            anyhow::bail!("{} already exists; pass --force to replace it", dest.display());
        }
        let old = temp_sibling(dest, "old");
        fs::rename(dest, &old).with_context(|| format!("cannot move {} aside", dest.display()))?;
        fs::rename(tmp, dest).with_context(|| format!("cannot rename {} to {}", tmp.display(), dest.display()))?;
        fs::remove_dir_all(&old).with_context(|| format!("cannot remove the old {}", old.display()))?;
    } else {
        if let Some(dir) = dest.parent().filter(|d| !d.as_os_str().is_empty()) {
            fs::create_dir_all(dir).with_context(|| format!("cannot create folder {}", dir.display()))?;
        }
        fs::rename(tmp, dest).with_context(|| format!("cannot rename {} to {}", tmp.display(), dest.display()))?;
    }
    Ok(())
}

/// Removes a temporary folder when dropped unless disarmed: an error or a panic half-way
/// through building a dataset leaves nothing behind.
pub struct TempDirGuard {
    path: PathBuf,
    armed: bool,
}

impl TempDirGuard {
    pub fn new(path: PathBuf) -> Result<Self> {
        if path.exists() {
            fs::remove_dir_all(&path).with_context(|| format!("cannot clear {}", path.display()))?;
        }
        fs::create_dir_all(&path).with_context(|| format!("cannot create {}", path.display()))?;
        Ok(TempDirGuard { path, armed: true })
    }
    pub fn path(&self) -> &Path {
        &self.path
    }
    pub fn disarm(mut self) -> PathBuf {
        self.armed = false;
        self.path.clone()
    }
}

impl Drop for TempDirGuard {
    fn drop(&mut self) {
        if self.armed {
            let _ = fs::remove_dir_all(&self.path);
        }
    }
}

/// A lock file holding the owner's process identity (pid, start time, boot), removed on
/// drop. A lock whose process is gone (or whose pid now belongs to another process) is stale
/// and taken over; a live one is an error built by `busy` from the owner's pid.
pub struct PidLock(PathBuf);

impl PidLock {
    /// The pid of the live process holding the lock at `path`, if any.
    pub fn holder(path: &Path) -> Option<u32> {
        let owner = fs::read_to_string(path).ok().and_then(|s| crate::process::ProcessId::parse_line(&s))?;
        owner.is_alive().then_some(owner.pid)
    }

    pub fn take(path: &Path, busy: impl Fn(u32) -> String) -> Result<PidLock> {
        let me = crate::process::ProcessId::current();
        for _ in 0..2 {
            match fs::OpenOptions::new().write(true).create_new(true).open(path) {
                Ok(mut f) => {
                    write!(f, "{}", me.to_line()).with_context(|| format!("cannot write {}", path.display()))?;
                    return Ok(PidLock(path.to_path_buf()));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let owner = fs::read_to_string(path).ok().and_then(|s| crate::process::ProcessId::parse_line(&s));
                    if let Some(o) = owner.filter(|o| o.is_alive()) {
                        anyhow::bail!("{}", busy(o.pid));
                    }
                    // Stale: its process is gone. Take it over.
                    if let Err(e) = fs::remove_file(path) {
                        if e.kind() != std::io::ErrorKind::NotFound {
                            return Err(e).with_context(|| format!("cannot remove the stale lock {}", path.display()));
                        }
                    }
                }
                Err(e) => return Err(e).with_context(|| format!("cannot take the lock {}", path.display())),
            }
        }
        anyhow::bail!("cannot take the lock {}: another process keeps re-creating it", path.display())
    }
}

impl Drop for PidLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_replaces_whole_file() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("sub/a.txt");
        write_file(&p, b"one").unwrap();
        write_file(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(fs::read_dir(p.parent().unwrap()).unwrap().count(), 1, "no temp file left");
    }

    #[test]
    fn commit_dir_refuses_then_replaces() {
        let d = tempfile::tempdir().unwrap();
        let dest = d.path().join("data");
        fs::create_dir(&dest).unwrap();
        fs::write(dest.join("old"), b"x").unwrap();
        let tmp = d.path().join("tmp");
        fs::create_dir(&tmp).unwrap();
        fs::write(tmp.join("new"), b"y").unwrap();
        assert!(commit_dir(&tmp, &dest, false).is_err());
        commit_dir(&tmp, &dest, true).unwrap();
        assert!(dest.join("new").exists() && !dest.join("old").exists());
    }

    #[test]
    fn guard_cleans_up_unless_disarmed() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("t");
        drop(TempDirGuard::new(p.clone()).unwrap());
        assert!(!p.exists());
        let g = TempDirGuard::new(p.clone()).unwrap();
        g.disarm();
        assert!(p.exists());
    }

    #[test]
    fn a_lock_is_refused_while_its_owner_lives_and_taken_over_from_a_foreign_pid() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join(".lock");
        let held = PidLock::take(&p, |pid| format!("held by {pid}")).unwrap();
        let e = PidLock::take(&p, |pid| format!("held by {pid}")).err().unwrap().to_string();
        assert_eq!(e, format!("held by {}", std::process::id()));
        drop(held);
        assert!(!p.exists());
        // A live but unrelated pid (init) written by hand is not an owner.
        fs::write(&p, "1").unwrap();
        let _l = PidLock::take(&p, |pid| format!("held by {pid}")).unwrap();
        assert!(fs::read_to_string(&p).unwrap().starts_with(&format!("{} ", std::process::id())));
    }

    #[test]
    fn a_lock_that_cannot_be_created_says_why() {
        let e = PidLock::take(Path::new("/nonexistent-dir/x/.lock"), |_| String::new()).err().unwrap();
        let msg = format!("{e:#}");
        assert!(msg.contains("cannot take the lock /nonexistent-dir/x/.lock: No such file"), "{msg}");
    }
}
