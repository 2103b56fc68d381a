//! Atomic output directories: everything is written into a hidden temporary
//! directory beside the destination and renamed into place at the end, so a
//! failed run leaves no half-written output (and an earlier good output
//! stays untouched).
//!
//! ```text
//!  new(DIR) ──► .DIR.tmp-PID/ ◄── write(rel, bytes) / create(rel) (streamed)
//!                    │
//!  commit() ── DIR ──► .DIR.old-PID ; .DIR.tmp-PID ──► DIR ; remove .DIR.old-PID
//!  drop without commit ──► .DIR.tmp-PID removed, DIR untouched
//! ```
//!
//! # Rules
//! * A file name `rel` is a relative path that stays inside the directory:
//!   no root, no drive prefix and no `..` component (else `InvalidInput`).
//! * Subdirectories of `rel` are created as needed.

use std::fs;
use std::io;
use std::path::{Component, Path, PathBuf};

/// A temporary directory that becomes `dest` on [`StagedDir::commit`] and is
/// removed if dropped uncommitted.
pub struct StagedDir {
    tmp: PathBuf,
    dest: PathBuf,
    committed: bool,
}

impl StagedDir {
    /// Creates `.<name>.tmp-<pid>` beside `dest` (the parent must exist or be creatable).
    pub fn new(dest: &Path) -> io::Result<StagedDir> {
        let name = dest.file_name().ok_or_else(|| {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("--out {}: not a directory name", dest.display()),
            )
        })?;
        let parent = match dest.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent)?;
        if dest.exists() && !dest.is_dir() {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!("--out {}: exists and is not a directory", dest.display()),
            ));
        }
        let tmp = parent.join(format!(
            ".{}.tmp-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        if tmp.exists() {
            fs::remove_dir_all(&tmp)?;
        }
        fs::create_dir(&tmp)?;
        Ok(StagedDir {
            tmp,
            dest: dest.to_path_buf(),
            committed: false,
        })
    }

    /// Writes one file into the staging directory (creating subdirectories).
    pub fn write(&self, rel: &str, contents: impl AsRef<[u8]>) -> io::Result<()> {
        fs::write(self.path_of(rel)?, contents)
    }

    /// Creates one file in the staging directory for streamed writing (wrap
    /// it in a `BufWriter`); subdirectories are created as needed.
    pub fn create(&self, rel: &str) -> io::Result<fs::File> {
        fs::File::create(self.path_of(rel)?)
    }

    /// The staged path of `rel` (subdirectories created), for a writer that
    /// opens the file itself; it moves to DIR/`rel` on [`StagedDir::commit`].
    pub fn path(&self, rel: &str) -> io::Result<PathBuf> {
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
        let p = self.tmp.join(r);
        if let Some(d) = p.parent() {
            fs::create_dir_all(d)?;
        }
        Ok(p)
    }

    /// Replaces `dest` with the staged directory.
    pub fn commit(mut self) -> io::Result<PathBuf> {
        let old = self.dest.with_file_name(format!(
            ".{}.old-{}",
            self.dest.file_name().unwrap_or_default().to_string_lossy(),
            std::process::id()
        ));
        let had_old = self.dest.exists();
        if had_old {
            fs::rename(&self.dest, &old)?;
        }
        if let Err(e) = fs::rename(&self.tmp, &self.dest) {
            if had_old {
                let _ = fs::rename(&old, &self.dest);
            }
            return Err(e);
        }
        if had_old {
            fs::remove_dir_all(&old)?;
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
        let stage = StagedDir::new(&dest).unwrap();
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
            let s = StagedDir::new(&dest).unwrap();
            s.write("a.txt", "half").unwrap();
        }
        assert!(!dest.exists());
        assert_eq!(
            fs::read_dir(&base).unwrap().count(),
            0,
            "staging dir left behind"
        );
        let s = StagedDir::new(&dest).unwrap();
        s.write("sub/b.txt", "one").unwrap();
        s.commit().unwrap();
        let s = StagedDir::new(&dest).unwrap();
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
        let s = StagedDir::new(&dest).unwrap();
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
        let s = StagedDir::new(&base.join("out")).unwrap();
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
}
