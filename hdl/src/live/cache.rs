//! Content-addressed build directories under `<workspace>/target/live/`.
//!
//! ```text
//!   key material (recipe tag, tool version, flags, top, wrapper, every file)
//!        │ FNV-1a 64, each item length-prefixed
//!        ▼
//!   target/live/<label>-<16 hex digits>/        ← exists ⇒ complete, reused
//!        ▲ rename (atomic)
//!   target/live/.tmp-<label>-<hash>-<pid>-<seq>/ ← built here, kept on failure
//! ```
//!
//! Rules:
//! - The directory name is the hash of everything that goes into the build,
//!   so a changed HDL file, wrapper, flag or tool version builds anew and an
//!   unchanged one is reused without running any tool.
//! - A build happens in a private temporary directory that is renamed into
//!   place only when complete. Two concurrent builders of the same key (two
//!   threads or two processes) both build; the first rename wins, the loser
//!   discards its copy and uses the winner's. A crash leaves only a `.tmp-`
//!   directory behind, never a half-built final one.
//! - Why FNV-1a and not `std`'s hasher: the name must be stable across Rust
//!   versions, platforms and runs (`DefaultHasher` promises none of that),
//!   and a cache key needs no cryptographic strength: with a handful of
//!   builds per machine a 64-bit collision has probability ~ n²/2⁶⁵.
//!   FNV-1a is ten lines and adds no dependency.

use crate::flow::{io_err, FlowError};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// 64-bit FNV-1a (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
#[derive(Clone, Debug)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Feeds raw bytes.
    pub fn bytes(&mut self, data: &[u8]) -> &mut Self {
        for &b in data {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
        self
    }

    /// Feeds one item, prefixed by its length (8 bytes, little endian), so
    /// that item boundaries are part of the hash (`"ab","c"` ≠ `"a","bc"`).
    pub fn item(&mut self, data: &[u8]) -> &mut Self {
        self.bytes(&(data.len() as u64).to_le_bytes());
        self.bytes(data)
    }

    /// The hash value.
    pub fn finish(&self) -> u64 {
        self.0
    }

    /// The hash as 16 lower-case hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// `<workspace>/target/live`, the root of the live-simulator builds.
pub fn live_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("target")
        .join("live")
}

static TMP_SEQ: AtomicUsize = AtomicUsize::new(0);

/// Where a build came from.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildDir {
    /// The final directory `<root>/<label>-<hash>`.
    pub dir: PathBuf,
    /// The hash (16 hex digits).
    pub hash: String,
    /// True if an existing build was reused (no tool ran).
    pub reused: bool,
    /// Seconds spent building (0 when reused).
    pub seconds: f64,
}

/// The directory `<root>/<label>-<hash>`, built by `build(tmp_dir)` if it
/// does not exist yet (see the [module rules](self)). `complete(dir)` tells
/// whether an existing directory holds a usable build (e.g. its library
/// exists); an incomplete one is an error naming it (delete it to rebuild).
pub fn ensure<F>(
    root: &Path,
    label: &str,
    hash: &str,
    complete: impl Fn(&Path) -> bool,
    build: F,
) -> Result<BuildDir, FlowError>
where
    F: FnOnce(&Path) -> Result<(), FlowError>,
{
    let dir = root.join(format!("{label}-{hash}"));
    let done = |dir: &Path, reused, seconds| -> Result<BuildDir, FlowError> {
        if complete(dir) {
            Ok(BuildDir {
                dir: dir.to_path_buf(),
                hash: hash.to_string(),
                reused,
                seconds,
            })
        } else {
            Err(FlowError::BadArg {
                param: "build directory".into(),
                msg: format!(
                    "{} exists but holds no complete build; delete it to rebuild",
                    dir.display()
                ),
            })
        }
    };
    if dir.is_dir() {
        return done(&dir, true, 0.0);
    }
    std::fs::create_dir_all(root).map_err(io_err(root))?;
    let seq = TMP_SEQ.fetch_add(1, Ordering::Relaxed);
    let tmp = root.join(format!(".tmp-{label}-{hash}-{}-{seq}", std::process::id()));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(io_err(&tmp))?;
    }
    std::fs::create_dir_all(&tmp).map_err(io_err(&tmp))?;
    let t0 = std::time::Instant::now();
    build(&tmp)?; // on failure the temporary directory stays, with its logs
    let seconds = t0.elapsed().as_secs_f64();
    if !complete(&tmp) {
        return Err(FlowError::BadArg {
            param: "build directory".into(),
            msg: format!(
                "the build in {} finished but produced no complete build",
                tmp.display()
            ),
        });
    }
    match std::fs::rename(&tmp, &dir) {
        Ok(()) => done(&dir, false, seconds),
        // another builder won the race: use its (identical) build
        Err(_) if dir.is_dir() => {
            let _ = std::fs::remove_dir_all(&tmp);
            done(&dir, true, seconds)
        }
        Err(e) => Err(FlowError::Io {
            path: dir.clone(),
            source: e,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Published FNV-1a 64 test vectors (Fowler/Noll/Vo reference set).
    #[test]
    fn fnv1a_matches_reference_vectors() {
        assert_eq!(Fnv1a::default().finish(), 0xcbf2_9ce4_8422_2325);
        assert_eq!(Fnv1a::default().bytes(b"a").finish(), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(
            Fnv1a::default().bytes(b"foobar").finish(),
            0x8594_4171_f739_67e8
        );
    }

    #[test]
    fn items_are_length_prefixed() {
        let mut x = Fnv1a::default();
        x.item(b"ab").item(b"c");
        let mut y = Fnv1a::default();
        y.item(b"a").item(b"bc");
        assert_ne!(x.finish(), y.finish());
        assert_eq!(x.hex().len(), 16);
    }

    fn scratch(name: &str) -> PathBuf {
        let d = crate::flow::flow_root().join(format!("cache-test-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn builds_once_then_reuses() {
        let root = scratch("reuse");
        let ok = |d: &Path| d.join("lib").is_file();
        let mk = |d: &Path| std::fs::write(d.join("lib"), "x").map_err(io_err(d));
        let a = ensure(&root, "t", "0123", ok, mk).unwrap();
        assert!(!a.reused);
        let b = ensure(&root, "t", "0123", ok, |_| panic!("must not rebuild")).unwrap();
        assert!(b.reused);
        assert_eq!(a.dir, b.dir);
        let c = ensure(&root, "t", "4567", ok, mk).unwrap();
        assert_ne!(a.dir, c.dir);
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn concurrent_builders_agree() {
        let root = scratch("race");
        let ok = |d: &Path| d.join("lib").is_file();
        let dirs: Vec<PathBuf> = std::thread::scope(|s| {
            let h: Vec<_> = (0..4)
                .map(|k| {
                    let root = &root;
                    s.spawn(move || {
                        ensure(root, "t", "race", ok, |d| {
                            std::thread::sleep(std::time::Duration::from_millis(20));
                            std::fs::write(d.join("lib"), format!("{k}")).map_err(io_err(d))
                        })
                        .unwrap()
                        .dir
                    })
                })
                .collect();
            h.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert!(dirs.iter().all(|d| d == &dirs[0]));
        let left: Vec<_> = std::fs::read_dir(&root)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left.len(), 1, "only the final directory remains: {left:?}");
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn incomplete_directory_is_an_error_naming_it() {
        let root = scratch("incomplete");
        std::fs::create_dir_all(root.join("t-dead")).unwrap();
        let e = ensure(&root, "t", "dead", |d| d.join("lib").is_file(), |_| Ok(()))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t-dead") && e.contains("no complete build"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&root);
    }
}
