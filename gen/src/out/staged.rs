//! Atomic output directories: everything is written into a hidden temporary
//! directory beside the destination and swapped into place at the end, so a
//! failed or killed run leaves no half-written output (and an earlier good
//! output stays untouched). Which directories may be replaced at all is
//! [`super::guard`]'s business; every command that takes `--out` goes
//! through [`StagedDir::new`], and so through those rules.
//!
//! ```text
//!  new(DIR, command, force) ── guard::accept ──► .DIR.jcservo-tmp-PID/  (.jcservo-out first)
//!                                                    ▲
//!                      write(rel, bytes) / create(rel) / path(rel) (streamed)
//!                                                    │
//!  commit() ── DIR ⇄ .DIR.jcservo-tmp-PID (one atomic exchange) ; remove the old one
//!  drop without commit ──► .DIR.jcservo-tmp-PID removed, DIR untouched
//! ```
//!
//! # Rules
//! * DIR is the resolved directory (a symlink at `--out` is followed once
//!   and kept: its target is replaced).
//! * At every instant DIR is either the old output or the new one. On
//!   Linux the swap is one `renameat2(RENAME_EXCHANGE)`; where the file
//!   system cannot exchange, two renames, with DIR missing between them.
//! * A run that is killed (SIGKILL, Ctrl-C) leaves at most one sibling
//!   `.DIR.jcservo-tmp-PID` (or `.DIR.jcservo-old-PID` after a failed
//!   fallback); the next run for DIR removes those whose process is gone.
//!   Removal never follows a symlink inside the removed tree (it deletes the
//!   link, as `std::fs::remove_dir_all` does).
//! * At the commit the rules are checked again: a directory that became
//!   foreign meanwhile is not replaced, and the new output stays in the
//!   temporary sibling, whose path the error names.
//! * A file name `rel` is a relative path that stays inside the directory:
//!   no root, no drive prefix and no `..` component (else `InvalidInput`),
//!   and not the marker's name. Subdirectories of `rel` are created as needed.

use std::fs;
use std::io;
use std::path::{Component, Path, PathBuf};

use super::guard::{self, MARKER};

/// The temporary siblings of an output directory are named
/// `.<name><TMP_TAG><pid>` (and `<OLD_TAG>` for a fallback's old copy).
const TMP_TAG: &str = ".jcservo-tmp-";
const OLD_TAG: &str = ".jcservo-old-";

/// A temporary directory that becomes `dest` on [`StagedDir::commit`] and is
/// removed if dropped uncommitted.
pub(crate) struct StagedDir {
    tmp: PathBuf,
    dest: PathBuf,
    force: bool,
    committed: bool,
}

impl StagedDir {
    /// Checks `dest` against the output rules ([`guard::accept`]; `force`
    /// lets a foreign directory be replaced), removes stale temporaries a
    /// killed run left beside it, and creates the staging directory with the
    /// marker naming `command`. Refused: nothing is written.
    pub(crate) fn new(dest: &Path, command: &str, force: bool) -> io::Result<StagedDir> {
        Ok(StagedDir::open(dest, command, force, false)?.0)
    }

    /// As [`StagedDir::new`], but a stage that a killed run of the same
    /// `command` left for DIR is taken over with its files (the newest, if
    /// several; the others are removed); the flag says whether one was.
    pub(crate) fn resume(dest: &Path, command: &str, force: bool) -> io::Result<(StagedDir, bool)> {
        StagedDir::open(dest, command, force, true)
    }

    fn open(dest: &Path, command: &str, force: bool, adopt: bool) -> io::Result<(StagedDir, bool)> {
        let dest = guard::accept(dest, force)?;
        let (parent, name) = split(&dest)?;
        fs::create_dir_all(&parent)?;
        let tmp = parent.join(format!(".{name}{TMP_TAG}{}", std::process::id()));
        if fs::symlink_metadata(&tmp).is_ok() {
            fs::remove_dir_all(&tmp)?;
        }
        let adopted = remove_stale(&parent, &name, adopt.then_some(command))?;
        match &adopted {
            Some(old) => fs::rename(old, &tmp)?,
            None => fs::create_dir(&tmp)?,
        }
        let stage = StagedDir {
            tmp,
            dest,
            force,
            committed: false,
        };
        fs::write(stage.tmp.join(MARKER), guard::marker_text(command))?;
        Ok((stage, adopted.is_some()))
    }

    /// The directory this stage will replace (absolute, symlinks resolved).
    pub(crate) fn dest(&self) -> &Path {
        &self.dest
    }

    /// Writes one file into the staging directory (creating subdirectories).
    pub(crate) fn write(&self, rel: &str, contents: impl AsRef<[u8]>) -> io::Result<()> {
        fs::write(self.path_of(rel)?, contents)
    }

    /// Creates one file in the staging directory for streamed writing (wrap
    /// it in a `BufWriter`); subdirectories are created as needed.
    pub(crate) fn create(&self, rel: &str) -> io::Result<fs::File> {
        fs::File::create(self.path_of(rel)?)
    }

    /// The staged path of `rel` (subdirectories created), for a writer that
    /// opens the file itself; it moves to DIR/`rel` on [`StagedDir::commit`].
    pub(crate) fn path(&self, rel: &str) -> io::Result<PathBuf> {
        self.path_of(rel)
    }

    /// The staged path of `rel`, after checking that it stays inside.
    fn path_of(&self, rel: &str) -> io::Result<PathBuf> {
        let r = Path::new(rel);
        let inside = !rel.is_empty()
            && r.components()
                .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
        if !inside {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "file name `{rel}` must be a non-empty relative path without `..` \
                     (inside the output directory)"
                ),
            ));
        }
        if r.components().eq(Path::new(MARKER).components()) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("file name `{rel}` is the output directory's marker"),
            ));
        }
        let p = self.tmp.join(r);
        if let Some(d) = p.parent() {
            fs::create_dir_all(d)?;
        }
        Ok(p)
    }

    /// Replaces `dest` with the staged directory and returns `dest`.
    pub(crate) fn commit(mut self) -> io::Result<PathBuf> {
        match fs::symlink_metadata(&self.dest) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => fs::rename(&self.tmp, &self.dest)?,
            Err(e) => return Err(e),
            Ok(m) => {
                if !m.is_dir() || !(self.force || guard::is_ours_or_empty(&self.dest)?) {
                    self.committed = true; // keep the new output where it is
                    return Err(io::Error::new(
                        io::ErrorKind::AlreadyExists,
                        format!(
                            "{} changed during the run and is no longer a jcservo output; \
                             it was left as it is, and the new output is in {}",
                            self.dest.display(),
                            self.tmp.display()
                        ),
                    ));
                }
                swap(&self.tmp, &self.dest)?;
                // the temporary name now holds the old output
                fs::remove_dir_all(&self.tmp)?;
            }
        }
        self.committed = true;
        Ok(self.dest.clone())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

/// `dest`'s parent and file name.
fn split(dest: &Path) -> io::Result<(PathBuf, String)> {
    match (dest.parent(), dest.file_name()) {
        (Some(p), Some(n)) => Ok((p.to_path_buf(), n.to_string_lossy().into_owned())),
        _ => Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{}: not a directory name", dest.display()),
        )),
    }
}

/// Exchanges the directories `a` and `b` (both exist): atomically where
/// the system can, else by [`swap_by_renames`].
fn swap(a: &Path, b: &Path) -> io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{renameat_with, RenameFlags, CWD};
        match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
            Ok(()) => return Ok(()),
            Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {}
            Err(e) => return Err(e.into()),
        }
    }
    swap_by_renames(a, b)
}

/// The exchange in three renames, through `.<b>.jcservo-old-PID` (DIR is
/// missing between the first two).
fn swap_by_renames(a: &Path, b: &Path) -> io::Result<()> {
    let (parent, name) = split(b)?;
    let old = parent.join(format!(".{name}{OLD_TAG}{}", std::process::id()));
    fs::rename(b, &old)?;
    if let Err(e) = fs::rename(a, b) {
        let _ = fs::rename(&old, b);
        return Err(e);
    }
    // as after an exchange: `a` holds the old output
    fs::rename(&old, a)
}

/// Removes `.<name>.jcservo-tmp-PID` / `-old-PID` directories in `parent`
/// whose process no longer runs (a killed run's leftovers); with `adopt`,
/// the newest such stage whose marker names that command is kept and
/// returned instead.
fn remove_stale(parent: &Path, name: &str, adopt: Option<&str>) -> io::Result<Option<PathBuf>> {
    let Ok(rd) = fs::read_dir(parent) else {
        return Ok(None);
    };
    let mut dead: Vec<(std::time::SystemTime, PathBuf, bool)> = Vec::new();
    for e in rd.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = stale_pid(&file, name) else {
            continue;
        };
        let is_dir = e.file_type().map(|t| t.is_dir()).unwrap_or(false);
        if is_dir && pid != std::process::id() && !process_runs(pid) {
            let p = e.path();
            let when = fs::metadata(&p)
                .and_then(|m| m.modified())
                .unwrap_or(std::time::UNIX_EPOCH);
            let stage = file.contains(TMP_TAG) && adopt.is_some_and(|c| marker_names(&p, c));
            dead.push((when, p, stage));
        }
    }
    dead.sort();
    let keep = dead.iter().rposition(|d| d.2);
    let mut adopted = None;
    for (k, (_, p, _)) in dead.into_iter().enumerate() {
        if Some(k) == keep {
            adopted = Some(p);
        } else {
            fs::remove_dir_all(p)?;
        }
    }
    Ok(adopted)
}

/// The marker in `dir` names `command`.
fn marker_names(dir: &Path, command: &str) -> bool {
    guard::has_marker(dir)
        && fs::read_to_string(dir.join(MARKER))
            .is_ok_and(|t| t.lines().any(|l| l == format!("command = \"{command}\"")))
}

/// The PID in a temporary sibling's name `file` of the output `name`.
fn stale_pid(file: &str, name: &str) -> Option<u32> {
    let rest = file.strip_prefix('.')?.strip_prefix(name)?;
    let pid = rest
        .strip_prefix(TMP_TAG)
        .or_else(|| rest.strip_prefix(OLD_TAG))?;
    pid.parse().ok()
}

/// Whether process `pid` exists (Linux: `/proc/PID`; elsewhere every
/// process is assumed to run, so nothing is removed).
fn process_runs(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An empty scratch directory of its own for each test.
    fn scratch(name: &str) -> PathBuf {
        let base =
            std::env::temp_dir().join(format!("jcservo_outdir_{name}_{}", std::process::id()));
        let _ = fs::remove_dir_all(&base);
        base
    }

    #[test]
    fn a_path_opened_elsewhere_moves_with_the_commit() {
        let base = scratch("path");
        let dest = base.join("out");
        let stage = StagedDir::new(&dest, "test", false).unwrap();
        let p = stage.path("sub/w.vcd").unwrap();
        std::fs::write(&p, "x").unwrap();
        assert!(!dest.exists(), "nothing at DIR before the commit");
        assert!(stage.path("../escape").is_err());
        stage.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(dest.join("sub/w.vcd")).unwrap(),
            "x"
        );
        std::fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn dropped_stage_leaves_nothing_and_commit_replaces() {
        let base = scratch("replace");
        let dest = base.join("out");
        {
            let s = StagedDir::new(&dest, "test", false).unwrap();
            s.write("a.txt", "half").unwrap();
        }
        assert!(!dest.exists());
        assert_eq!(
            fs::read_dir(&base).unwrap().count(),
            0,
            "staging dir left behind"
        );
        let s = StagedDir::new(&dest, "test", false).unwrap();
        s.write("sub/b.txt", "one").unwrap();
        s.commit().unwrap();
        let s = StagedDir::new(&dest, "test", false).unwrap();
        s.write("c.txt", "two").unwrap();
        s.commit().unwrap();
        assert!(
            !dest.join("sub/b.txt").exists(),
            "old output must be replaced whole"
        );
        assert_eq!(fs::read_to_string(dest.join("c.txt")).unwrap(), "two");
        assert_eq!(fs::read_dir(&base).unwrap().count(), 1);
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn created_file_streams_into_the_directory() {
        use std::io::Write as _;
        let base = scratch("create");
        let dest = base.join("out");
        let s = StagedDir::new(&dest, "test", false).unwrap();
        let mut f = io::BufWriter::new(s.create("deep/er/x.csv").unwrap());
        for k in 0..3 {
            writeln!(f, "{k}").unwrap();
        }
        drop(f);
        s.commit().unwrap();
        assert_eq!(
            fs::read_to_string(dest.join("deep/er/x.csv")).unwrap(),
            "0\n1\n2\n"
        );
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn names_escaping_the_directory_are_refused() {
        let base = scratch("escape");
        let s = StagedDir::new(&base.join("out"), "test", false).unwrap();
        for bad in ["../x", "/tmp/x", "a/../../x", ""] {
            let e = s.write(bad, "no").unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{bad}");
            assert_eq!(
                e.to_string(),
                format!(
                    "file name `{bad}` must be a non-empty relative path without `..` \
                     (inside the output directory)"
                )
            );
            assert!(s.create(bad).is_err(), "{bad}");
        }
        assert!(!base.join("x").exists());
        drop(s);
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn the_marker_names_the_command_and_a_foreign_directory_is_refused() {
        let base = scratch("marker");
        let dest = base.join("out");
        StagedDir::new(&dest, "cosim", false)
            .unwrap()
            .commit()
            .unwrap();
        let m = fs::read_to_string(dest.join(MARKER)).unwrap();
        assert!(m.starts_with(guard::MARKER_SIGNATURE), "{m}");
        assert!(m.contains("command = \"cosim\""), "{m}");
        let s = StagedDir::new(&dest, "test", false).unwrap();
        assert!(
            s.write(MARKER, "x").is_err(),
            "a writer may not forge the marker"
        );
        drop(s);
        let foreign = base.join("foreign");
        fs::create_dir_all(foreign.join("src")).unwrap();
        let e = StagedDir::new(&foreign, "test", false).err().unwrap();
        assert_eq!(e.kind(), io::ErrorKind::AlreadyExists);
        assert!(
            e.to_string()
                .starts_with("holds 1 entry, e.g. src/ and has no .jcservo-out"),
            "{e}"
        );
        assert_eq!(
            fs::read_dir(&base).unwrap().count(),
            2,
            "nothing written beside it"
        );
        let s = StagedDir::new(&foreign, "test", true).unwrap();
        s.commit().unwrap();
        assert!(!foreign.join("src").exists(), "--force replaces it");
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn a_directory_that_turns_foreign_during_the_run_is_kept() {
        let base = scratch("turns");
        let dest = base.join("out");
        fs::create_dir_all(&dest).unwrap();
        let s = StagedDir::new(&dest, "test", false).unwrap();
        s.write("new.txt", "new").unwrap();
        fs::write(dest.join("mine.txt"), "user").unwrap();
        let e = s.commit().unwrap_err();
        assert!(e.to_string().contains("changed during the run"), "{e}");
        assert_eq!(fs::read_to_string(dest.join("mine.txt")).unwrap(), "user");
        let left: Vec<_> = fs::read_dir(&base).unwrap().flatten().collect();
        assert_eq!(left.len(), 2, "DIR and the kept stage");
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let base = scratch("stale");
        let dest = base.join("out");
        // a PID above Linux's pid_max (2^22) never runs
        let dead = base.join(".out.jcservo-tmp-4194305");
        let dead_old = base.join(".out.jcservo-old-4194306");
        let live = base.join(format!(".out.jcservo-tmp-{}", std::process::id()));
        let other = base.join(".other.jcservo-tmp-4194305");
        for d in [&dead, &dead_old, &other] {
            fs::create_dir_all(d.join("x")).unwrap();
        }
        let s = StagedDir::new(&dest, "test", false).unwrap();
        assert!(
            !dead.exists() && !dead_old.exists(),
            "a dead run's leftovers"
        );
        assert!(
            other.exists(),
            "another output's temporaries are not ours to remove"
        );
        assert!(live.exists(), "this run's own stage");
        s.commit().unwrap();
        assert_eq!(stale_pid(".out.jcservo-tmp-12", "out"), Some(12));
        assert_eq!(stale_pid(".out.jcservo-old-7", "out"), Some(7));
        assert_eq!(stale_pid(".outx.jcservo-tmp-7", "out"), None);
        assert_eq!(stale_pid(".out.jcservo-tmp-x", "out"), None);
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn removing_the_old_output_does_not_follow_its_links() {
        let base = scratch("links");
        let dest = base.join("out");
        let keep = base.join("keep");
        fs::create_dir_all(&keep).unwrap();
        fs::write(keep.join("precious.txt"), "p").unwrap();
        let s = StagedDir::new(&dest, "test", false).unwrap();
        s.commit().unwrap();
        std::os::unix::fs::symlink(&keep, dest.join("link")).unwrap();
        let s = StagedDir::new(&dest, "test", false).unwrap();
        s.write("a.txt", "a").unwrap();
        s.commit().unwrap();
        assert!(!dest.join("link").exists());
        assert_eq!(fs::read_to_string(keep.join("precious.txt")).unwrap(), "p");
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn the_fallback_swap_exchanges_like_the_atomic_one() {
        let base = scratch("swap");
        let (a, b) = (base.join("a"), base.join("b"));
        fs::create_dir_all(&a).unwrap();
        fs::create_dir_all(&b).unwrap();
        fs::write(a.join("new"), "").unwrap();
        fs::write(b.join("old"), "").unwrap();
        swap(&a, &b).unwrap();
        assert!(b.join("new").exists() && a.join("old").exists());
        swap_by_renames(&a, &b).unwrap();
        assert!(b.join("old").exists() && a.join("new").exists());
        assert_eq!(fs::read_dir(&base).unwrap().count(), 2, "no old copy left");
        fs::remove_dir_all(&base).unwrap();
    }
}
