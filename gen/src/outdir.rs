//! Atomic output directories: everything is written into a hidden temporary
//! directory beside the destination and renamed into place at the end, so a
//! failed run leaves no half-written output (and an earlier good output
//! stays untouched).

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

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
        let p = self.tmp.join(rel);
        if let Some(d) = p.parent() {
            fs::create_dir_all(d)?;
        }
        fs::write(p, contents)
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

    #[test]
    fn dropped_stage_leaves_nothing_and_commit_replaces() {
        let base = std::env::temp_dir().join(format!("jcservo_outdir_{}", std::process::id()));
        let _ = fs::remove_dir_all(&base);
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
}
