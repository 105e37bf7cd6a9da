//! Atomic file output: bytes in, a complete file out (an exclusively created temporary file in
//! the same folder, then a rename); plus the process's list of live temporaries, for a signal
//! handler to remove.
//!
//! # Temporary files
//! A temporary for `dir/NAME` is `dir/.NAME.tmp-<pid>-<random>[.ext]`, created with `O_EXCL`
//! (the `tempfile` crate): a planted file or symlink of that name is never followed or
//! overwritten, and the random part makes the name unpredictable. The pid says who owns it:
//! [`temp_owner_is_gone`] lets a later run remove the leftovers of a dead run without touching a
//! live run's files.
//!
//! # Signals
//! The library installs no signal handler. Every temporary made here is listed until it is
//! renamed or removed; a program that wants interrupted runs to leave nothing behind calls
//! [`remove_live_temporaries`] from its own handler (the `meshshot` binary does, on SIGINT,
//! SIGTERM and SIGHUP), which also kills the child processes registered with
//! [`register_child`] (ffmpeg) when asked to.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Writes `path` atomically: the data goes to a hidden temporary file in the same folder
/// (created exclusively, with an unpredictable name), is flushed, then renamed over `path`.
/// A crash or kill leaves either the old file or the new one, never a half-written file (the
/// temporary is removed on error, and by [`remove_live_temporaries`] on a signal).
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    write_atomic_as(path, Durability::Synced, fill)
}

/// Whether [`write_atomic_as`] flushes the file's data to the disk before the rename.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Durability {
    /// `fdatasync` before the rename: after a power loss the file is the old one or the whole
    /// new one (what [`write_atomic`] does).
    #[default]
    Synced,
    /// No flush: a killed process still leaves the old file or the whole new one, but after a
    /// power loss the new name may hold an empty or cut-short file. For the many frames of a
    /// movie, where a flush per frame cost 0.4–0.8 s of a 5 s run on the machines measured and
    /// `--resume` checks that each frame it keeps is whole.
    Unsynced,
}

/// [`write_atomic`] with the choice of [`Durability`].
pub fn write_atomic_as(
    path: &Path,
    durability: Durability,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let (tmp, file) = TempFile::new_for(path, "")?;
    let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
    fill(&mut w)?;
    let file = w.into_inner().map_err(|e| e.into_error())?;
    if durability == Durability::Synced {
        file.sync_data().ok();
    }
    drop(file);
    tmp.persist(path)
}

/// A temporary file of ours: created exclusively, listed as live, removed on drop unless
/// persisted (renamed over its target).
pub struct TempFile {
    path: PathBuf,
    /// Still ours to remove.
    armed: bool,
}

impl TempFile {
    /// Creates `dir/.NAME.tmp-<pid>-<random><ext>` for `target` = `dir/NAME` (`ext` is kept at
    /// the end so that tools that pick a format by extension, like ffmpeg, still can), and
    /// returns it with the open file (the only handle: it is never opened by name again).
    pub fn new_for(target: &Path, ext: &str) -> std::io::Result<(TempFile, std::fs::File)> {
        let dir = parent_dir(target);
        let name = target
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let mut live = lock_live();
        if live.closed {
            return Err(std::io::Error::new(
                std::io::ErrorKind::Interrupted,
                "the program is stopping (signal)",
            ));
        }
        // `create_new` is O_CREAT|O_EXCL: never follows or reuses what is there. The mode is
        // std's default 0o666 less the umask, as for any file we write (tempfile's own
        // creation would give 0600, and the rename would keep it).
        let named = tempfile::Builder::new()
            .prefix(&format!(".{name}.tmp-{}-", std::process::id()))
            .suffix(ext)
            .rand_bytes(10)
            .make_in(dir, |path| {
                std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(path)
            })?;
        // Keep the file; we remove it ourselves (on drop, or from the signal handler's list).
        let (file, temp_path) = named.into_parts();
        let path = temp_path.keep().map_err(|e| e.error)?;
        live.paths.push(path.clone());
        Ok((TempFile { path, armed: true }, file))
    }

    /// Where the temporary file is (hidden, in the target's folder), e.g. to hand to ffmpeg.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the temporary over `target`.
    pub fn persist(mut self, target: &Path) -> std::io::Result<()> {
        let result = std::fs::rename(&self.path, target);
        if result.is_ok() {
            self.armed = false;
            unlist(&self.path);
        }
        result
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if self.armed {
            let _ = std::fs::remove_file(&self.path);
            unlist(&self.path);
        }
    }
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// The process's live temporaries and child processes.
struct Live {
    paths: Vec<PathBuf>,
    children: Vec<u32>,
    /// Set by [`remove_live_temporaries`]: no new temporary may be made after it.
    closed: bool,
}

static LIVE: Mutex<Live> = Mutex::new(Live {
    paths: Vec::new(),
    children: Vec::new(),
    closed: false,
});

fn lock_live() -> std::sync::MutexGuard<'static, Live> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

fn unlist(path: &Path) {
    let mut live = lock_live();
    if let Some(i) = live.paths.iter().position(|p| p == path) {
        live.paths.swap_remove(i);
    }
}

/// Lists a child process (ffmpeg) that writes one of our temporaries, so that
/// [`remove_live_temporaries`] can report it to the caller to stop; unlisted by
/// [`unregister_child`] when it has exited.
pub fn register_child(pid: u32) {
    lock_live().children.push(pid);
}

/// Takes a child off the list (it has exited).
pub fn unregister_child(pid: u32) {
    let mut live = lock_live();
    if let Some(i) = live.children.iter().position(|&p| p == pid) {
        live.children.swap_remove(i);
    }
}

/// For a signal handler (run on an ordinary thread, not in the signal context): stops making
/// temporaries, calls `kill_child` for each registered child (so that it cannot write its
/// output after we leave), then removes every live temporary. Returns how many were removed.
pub fn remove_live_temporaries(kill_child: impl Fn(u32)) -> usize {
    let mut live = lock_live();
    live.closed = true;
    for &pid in &live.children {
        kill_child(pid);
    }
    let mut removed = 0;
    for p in live.paths.drain(..) {
        if std::fs::remove_file(&p).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// The paths of the temporaries alive now (for tests and diagnostics).
pub fn live_temporaries() -> Vec<PathBuf> {
    lock_live().paths.clone()
}

/// When `name` is a temporary file name of ours for `target` (`.target.tmp-<pid>-<id>`,
/// optionally followed by an extension): the owner's pid.
pub fn temp_owner(name: &str, target: &str) -> Option<u32> {
    let rest = name
        .strip_prefix('.')?
        .strip_prefix(target)?
        .strip_prefix(".tmp-")?;
    let ids = rest.split_once('.').map_or(rest, |(ids, _ext)| ids);
    let (pid, id) = ids.split_once('-')?;
    let ok_id = !id.is_empty() && id.bytes().all(|b| b.is_ascii_alphanumeric());
    let ok_pid = !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit());
    (ok_id && ok_pid).then(|| pid.parse().ok()).flatten()
}

/// The target a temporary file name of ours stands for (`.name.tmp-...` -> `name`) and its
/// owner's pid.
pub fn temp_target(name: &str) -> Option<(&str, u32)> {
    let inner = name.strip_prefix('.')?;
    let at = inner.rfind(".tmp-")?;
    let target = &inner[..at];
    temp_owner(name, target).map(|pid| (target, pid))
}

/// Is the process that owns a temporary gone? Our own pid: gone when the file is not on our
/// live list. Another pid: gone when no such process exists (on Unix, `kill(pid, 0)` fails with
/// ESRCH). Elsewhere, and when unsure, the owner counts as alive: its file is kept.
pub fn temp_owner_is_gone(pid: u32, path: &Path) -> bool {
    if pid == std::process::id() {
        return !lock_live().paths.iter().any(|p| p == path);
    }
    process_is_gone(pid)
}

#[cfg(unix)]
fn process_is_gone(pid: u32) -> bool {
    let Ok(pid) = i32::try_from(pid) else {
        return false;
    };
    if pid <= 0 {
        return false;
    }
    // SAFETY: signal 0 checks for existence and permission; it sends nothing.
    let r = unsafe { libc::kill(pid, 0) };
    r != 0 && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH)
}

#[cfg(not(unix))]
fn process_is_gone(_pid: u32) -> bool {
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_carry_the_owner() {
        assert_eq!(temp_owner(".f.png.tmp-123-aZ09", "f.png"), Some(123));
        assert_eq!(temp_owner(".out.mp4.tmp-123-x0.mp4", "out.mp4"), Some(123));
        assert_eq!(temp_owner(".f.png.tmp-x-4", "f.png"), None);
        assert_eq!(temp_owner("f.png.tmp-1-4", "f.png"), None);
        assert_eq!(temp_target(".f0001.png.tmp-1-ab"), Some(("f0001.png", 1)));
        assert_eq!(temp_target(".f0001.png"), None);
    }

    #[test]
    fn a_temporary_is_listed_until_persisted_and_named_for_its_owner() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("x.bin");
        let (t, _file) = TempFile::new_for(&target, "").unwrap();
        let name = t.path().file_name().unwrap().to_str().unwrap().to_string();
        assert_eq!(temp_target(&name), Some(("x.bin", std::process::id())));
        assert!(live_temporaries().contains(&t.path().to_path_buf()));
        assert!(!temp_owner_is_gone(std::process::id(), t.path()));
        let p = t.path().to_path_buf();
        t.persist(&target).unwrap();
        assert!(!live_temporaries().contains(&p));
        assert!(target.is_file() && !p.exists());
    }

    #[cfg(unix)]
    #[test]
    fn a_planted_symlink_is_never_followed() {
        // An attacker who can write in the output folder plants symlinks at the names a
        // predictable scheme would use (`.NAME.tmp-<pid>-<n>`), pointing at a file of the
        // victim's. The write must neither follow them nor touch the victim.
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim.txt");
        std::fs::write(&victim, b"precious").unwrap();
        for n in 0..256 {
            let name = format!(".out.png.tmp-{}-{n}", std::process::id());
            std::os::unix::fs::symlink(&victim, dir.path().join(name)).unwrap();
        }
        let target = dir.path().join("out.png");
        write_atomic(&target, |w| w.write_all(b"new image")).unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
        assert_eq!(std::fs::read(&target).unwrap(), b"new image");
        // A symlink planted at the target itself is replaced (renamed over), not followed.
        std::fs::remove_file(&target).unwrap();
        std::os::unix::fs::symlink(&victim, &target).unwrap();
        write_atomic(&target, |w| w.write_all(b"again")).unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
        assert!(!std::fs::symlink_metadata(&target)
            .unwrap()
            .file_type()
            .is_symlink());
    }

    #[cfg(unix)]
    #[test]
    fn written_files_get_the_usual_permissions() {
        // 0o666 less the umask, like a file made by File::create (not tempfile's 0600).
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain");
        std::fs::File::create(&plain).unwrap();
        let ours = dir.path().join("ours");
        write_atomic(&ours, |w| w.write_all(b"x")).unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&ours), mode(&plain));
    }

    #[cfg(unix)]
    #[test]
    fn liveness_of_other_processes() {
        // pid 1 exists; a pid above the kernel's maximum (2^22) cannot.
        assert!(!process_is_gone(1));
        assert!(process_is_gone(4_194_305 + 7));
    }
}
