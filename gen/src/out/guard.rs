//! Which directory `--out DIR` may replace: jcservo replaces only what it
//! wrote.
//!
//! ```text
//!  --out DIR ──► resolve (a symlink at DIR is followed once, to its target)
//!                  │
//!                  ├─ /, the current directory or one of its ancestors,
//!                  │  the home directory or one of its ancestors ──► refused, even with --force
//!                  ├─ missing, or an empty directory ──────────────► replace
//!                  ├─ a directory holding .jcservo-out ────────────► replace (jcservo wrote it)
//!                  ├─ any other directory ─────────────────────────► refused, unless --force
//!                  └─ not a directory ─────────────────────────────► refused
//! ```
//!
//! # Rules
//! * Every output directory carries the marker file [`MARKER`] (written
//!   first, by [`crate::out::StagedDir`]), naming the command and version
//!   that made it. It must be a regular file whose first line is
//!   [`MARKER_SIGNATURE`]; a symlink or another file of that name is no
//!   marker.
//! * The resolved path is absolute and free of `.`, `..` and symlinks, so
//!   `--out "$PWD"`, `--out ../`, `--out ~` and a link to any of them are
//!   recognised however they are spelled.
//! * A dangling symlink at DIR is refused (its target is named): jcservo
//!   does not guess where the user meant the output to go.
//! * Nothing is written before a directory is accepted.

use std::fs;
use std::io;
use std::path::{Component, Path, PathBuf};

/// The marker file every jcservo output directory carries.
pub(crate) const MARKER: &str = ".jcservo-out";

/// The first line of [`MARKER`].
pub(crate) const MARKER_SIGNATURE: &str = "# jcservo output directory";

/// The marker's contents for `command`: the signature, then what made it.
pub(crate) fn marker_text(command: &str) -> String {
    format!(
        "{MARKER_SIGNATURE}: the next jcservo run with --out here replaces it whole.\n\
         command = \"{command}\"\n\
         version = \"{}\"\n",
        env!("CARGO_PKG_VERSION")
    )
}

fn refused(kind: io::ErrorKind, msg: String) -> io::Error {
    io::Error::new(kind, msg)
}

/// Checks `given` against the rules and returns the directory to replace
/// (its real path: absolute, symlinks resolved).
/// The errors name what `given` resolves to and why it is refused; they
/// do not repeat `given` itself (the caller prefixes `--out GIVEN: `).
pub(crate) fn accept(given: &Path, force: bool) -> io::Result<PathBuf> {
    let (dir, via) = resolve(given)?;
    let shown = |what: &str| match &via {
        Some(_) => format!("is a symlink to {}, which {what}", dir.display()),
        None => what.to_string(),
    };
    if let Some(why) = protected(&dir) {
        return Err(refused(
            io::ErrorKind::PermissionDenied,
            format!(
                "{}; jcservo never replaces it, not even with --force \
                 (name a subdirectory, e.g. --out out)",
                shown(&why)
            ),
        ));
    }
    let meta = match fs::symlink_metadata(&dir) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(dir),
        Err(e) => return Err(e),
    };
    if !meta.is_dir() {
        return Err(refused(
            io::ErrorKind::AlreadyExists,
            shown("exists and is not a directory"),
        ));
    }
    if force || is_ours_or_empty(&dir)? {
        return Ok(dir);
    }
    Err(refused(
        io::ErrorKind::AlreadyExists,
        format!(
            "{} and has no {MARKER}, so jcservo did not write it; jcservo replaces only \
             its own output directories: name a new or empty directory, or pass --force \
             to replace this one with everything in it",
            shown(&format!("holds {}", describe_entries(&dir)?))
        ),
    ))
}

/// `dir` is empty or carries the marker (it is an existing directory).
pub(crate) fn is_ours_or_empty(dir: &Path) -> io::Result<bool> {
    let mut it = fs::read_dir(dir)?;
    if it.next().is_none() {
        return Ok(true);
    }
    Ok(has_marker(dir))
}

/// `dir/.jcservo-out` is a regular file that starts with the signature.
pub(crate) fn has_marker(dir: &Path) -> bool {
    let p = dir.join(MARKER);
    match fs::symlink_metadata(&p) {
        Ok(m) if m.is_file() => fs::read_to_string(&p)
            .map(|t| t.starts_with(MARKER_SIGNATURE))
            .unwrap_or(false),
        _ => false,
    }
}

/// "3 entries, e.g. main.rs, src/": the count and the first two names in
/// sorted order, directories with a trailing `/`.
pub(crate) fn describe_entries(dir: &Path) -> io::Result<String> {
    let mut names = Vec::new();
    for e in fs::read_dir(dir)? {
        let e = e?;
        let slash = if e.file_type()?.is_dir() { "/" } else { "" };
        names.push(format!("{}{slash}", e.file_name().to_string_lossy()));
    }
    names.sort();
    let n = names.len();
    let noun = if n == 1 { "entry" } else { "entries" };
    let eg: Vec<&str> = names.iter().take(2).map(String::as_str).collect();
    Ok(format!("{n} {noun}, e.g. {}", eg.join(", ")))
}

/// Why `dir` may never be replaced, if it may not: the root, the current
/// directory, the home directory, or an ancestor of either.
fn protected(dir: &Path) -> Option<String> {
    if dir.parent().is_none() {
        return Some("is the root directory".into());
    }
    let real = |p: PathBuf| fs::canonicalize(&p).unwrap_or(p);
    let cwd = std::env::current_dir().ok().map(real);
    let home = std::env::var_os("HOME")
        .filter(|h| !h.is_empty())
        .map(|h| real(PathBuf::from(h)));
    for (place, p) in [("current", cwd), ("home", home)] {
        let Some(p) = p else { continue };
        if p == dir {
            return Some(format!("is the {place} directory"));
        }
        if p.starts_with(dir) {
            return Some(format!(
                "is an ancestor of the {place} directory ({})",
                p.display()
            ));
        }
    }
    None
}

/// The real path of `given` (absolute, no `.`/`..`, symlinks resolved) and,
/// when `given` itself is a symlink, what it pointed to.
fn resolve(given: &Path) -> io::Result<(PathBuf, Option<PathBuf>)> {
    if given.as_os_str().is_empty() {
        return Err(refused(
            io::ErrorKind::InvalidInput,
            "is empty: name a directory".into(),
        ));
    }
    let abs = std::path::absolute(given)?;
    let link = match fs::symlink_metadata(&abs) {
        Ok(m) if m.file_type().is_symlink() => Some(fs::read_link(&abs)?),
        _ => None,
    };
    if let Some(t) = &link {
        if !abs.exists() {
            return Err(refused(
                io::ErrorKind::NotFound,
                format!(
                    "is a symlink to {}, which does not exist: create it or remove the link",
                    t.display()
                ),
            ));
        }
    }
    Ok((real_path(&abs)?, link))
}

/// `abs` resolved component by component, as the kernel would: an
/// existing prefix is canonicalised (its symlinks followed, its `..` taken
/// in the real parent), and once a component does not exist the rest (which
/// then cannot hold a symlink) is folded lexically.
fn real_path(abs: &Path) -> io::Result<PathBuf> {
    let mut out = PathBuf::new();
    let mut exists = true;
    for c in abs.components() {
        match c {
            Component::Prefix(_) | Component::RootDir => out.push(c.as_os_str()),
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            Component::Normal(n) => {
                out.push(n);
                if exists && fs::symlink_metadata(&out).is_ok() {
                    out = fs::canonicalize(&out)?;
                } else {
                    exists = false;
                }
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let p = std::env::temp_dir().join(format!("jcservo_guard_{name}_{}", std::process::id()));
        let _ = fs::remove_dir_all(&p);
        fs::create_dir_all(&p).unwrap();
        fs::canonicalize(p).unwrap()
    }

    #[test]
    fn entries_are_counted_and_the_first_named() {
        let d = scratch("entries");
        fs::create_dir(d.join("src")).unwrap();
        fs::write(d.join("main.rs"), "").unwrap();
        fs::write(d.join("z.txt"), "").unwrap();
        assert_eq!(
            describe_entries(&d).unwrap(),
            "3 entries, e.g. main.rs, src/"
        );
        fs::remove_file(d.join("main.rs")).unwrap();
        fs::remove_file(d.join("z.txt")).unwrap();
        assert_eq!(describe_entries(&d).unwrap(), "1 entry, e.g. src/");
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_marker_is_a_regular_file_with_the_signature() {
        let d = scratch("marker");
        assert!(!has_marker(&d));
        fs::write(d.join(MARKER), "something else\n").unwrap();
        assert!(!has_marker(&d), "a foreign file of that name");
        fs::write(d.join(MARKER), marker_text("gen")).unwrap();
        assert!(has_marker(&d));
        fs::remove_file(d.join(MARKER)).unwrap();
        let other = scratch("marker_target");
        fs::write(other.join("m"), marker_text("gen")).unwrap();
        std::os::unix::fs::symlink(other.join("m"), d.join(MARKER)).unwrap();
        assert!(!has_marker(&d), "a symlink is no marker");
        fs::remove_dir_all(&d).unwrap();
        fs::remove_dir_all(&other).unwrap();
    }

    #[test]
    fn dot_dot_is_taken_in_the_real_parent_and_folded_where_nothing_exists() {
        let d = scratch("fold");
        let got = real_path(&d.join("a/b/../c/./d")).unwrap();
        assert_eq!(got, d.join("a/c/d"));
        // through a link, `..` is the parent of the link's target
        fs::create_dir_all(d.join("x/y")).unwrap();
        std::os::unix::fs::symlink(d.join("x/y"), d.join("l")).unwrap();
        assert_eq!(real_path(&d.join("l/../z")).unwrap(), d.join("x/z"));
        assert_eq!(real_path(&d.join("l")).unwrap(), d.join("x/y"));
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn root_and_ancestors_of_the_current_directory_are_protected() {
        assert_eq!(
            protected(Path::new("/")).as_deref(),
            Some("is the root directory")
        );
        let cwd = fs::canonicalize(std::env::current_dir().unwrap()).unwrap();
        assert_eq!(protected(&cwd).as_deref(), Some("is the current directory"));
        let up = cwd.parent().unwrap();
        assert_eq!(
            protected(up),
            Some(format!(
                "is an ancestor of the current directory ({})",
                cwd.display()
            ))
        );
        assert_eq!(protected(&cwd.join("out-that-is-not-there")), None);
    }
}
