//! `--out DIR` on every command that takes it (gen, build, step, cosim,
//! experiments): jcservo replaces a directory only if it wrote it (it holds
//! `.jcservo-out`) or it is empty; a foreign one is refused unless
//! `--force`, and the current directory, its ancestors, the home directory
//! and `/` are refused whatever the flags. A symlink is resolved once and
//! kept. A run killed midway leaves the old output and one temporary
//! sibling, which the next run removes.
//!
//! `build`'s replacement through a link runs in `build_cli.rs` (it needs
//! the whole bitstream flow); its refusals are here, as they happen before
//! any tool runs.

mod common;
use common::{bin, entries, scratch};

use std::os::unix::fs::symlink;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Each command with the arguments of a short run, but for `--out`.
const COMMANDS: [(&str, &[&str]); 5] = [
    ("gen", &["gen", "--lang", "verilog"]),
    ("build", &["build", "--board", "hx8k-breakout"]),
    (
        "step",
        &["step", "--controller", "toc2", "--duration", "0.05"],
    ),
    (
        "cosim",
        &["cosim", "--duration", "0.002", "--vcd-window", "none"],
    ),
    (
        "experiments",
        &["experiments", "--only", "2-1", "--jobs", "1"],
    ),
];

/// The commands that a test here runs to completion (build's in build_cli.rs).
fn quick() -> impl Iterator<Item = (&'static str, &'static [&'static str])> {
    COMMANDS.into_iter().filter(|(c, _)| *c != "build")
}

/// Runs `args` + `--out out` (+ `--force`) in `cwd` with `HOME` = `home`.
fn run(args: &[&str], out: &Path, force: bool, cwd: &Path, home: &Path) -> Output {
    let mut c: Command = bin();
    c.args(args)
        .arg("--out")
        .arg(out)
        .current_dir(cwd)
        .env("HOME", home);
    if force {
        c.arg("--force");
    }
    c.output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A directory with a user's files in it, and what they hold.
fn foreign(dir: &Path) -> Vec<(PathBuf, &'static str)> {
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let files = vec![
        (dir.join("src/main.rs"), "fn main() {}\n"),
        (dir.join("notes.txt"), "my notes\n"),
    ];
    for (p, t) in &files {
        std::fs::write(p, t).unwrap();
    }
    files
}

fn intact(files: &[(PathBuf, &str)]) -> bool {
    files
        .iter()
        .all(|(p, t)| std::fs::read_to_string(p).ok().as_deref() == Some(*t))
}

/// The command a marker names.
fn marker_command(dir: &Path) -> String {
    let m = std::fs::read_to_string(dir.join(".jcservo-out")).unwrap();
    assert!(m.starts_with("# jcservo output directory"), "{m}");
    m.lines()
        .find_map(|l| l.strip_prefix("command = "))
        .unwrap_or_else(|| panic!("no command in {m}"))
        .trim_matches('"')
        .to_string()
}

/// `--out` naming a directory the user owns: refused, nothing touched or
/// written beside it, the message naming the directory and what is in it.
#[test]
fn a_foreign_directory_is_refused_by_every_command_and_kept() {
    let base = scratch("foreign");
    let home = base.join("home");
    std::fs::create_dir_all(&home).unwrap();
    let dir = base.join("work");
    let files = foreign(&dir);
    let link = base.join("link");
    symlink(&dir, &link).unwrap();
    for (cmd, args) in COMMANDS {
        for (out, shown) in [
            (
                &dir,
                "holds 2 entries, e.g. notes.txt, src/ and has no .jcservo-out".to_string(),
            ),
            (
                &link,
                format!(
                    "is a symlink to {}, which holds 2 entries, e.g. notes.txt, src/",
                    dir.display()
                ),
            ),
        ] {
            let o = run(args, out, false, &base, &home);
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{cmd} {}: {e}", out.display());
            let want = format!("jcservo: error: --out {}: {shown}", out.display());
            assert!(e.contains(&want), "{cmd}: `{e}` lacks `{want}`");
            assert!(e.contains("--force"), "{cmd}: the way out is named: {e}");
            assert!(intact(&files), "{cmd} touched the user's files");
            assert_eq!(entries(&dir), ["notes.txt", "src"], "{cmd}");
            assert_eq!(
                entries(&base),
                ["home", "link", "work"],
                "{cmd} wrote beside it"
            );
        }
    }
    std::fs::remove_dir_all(&base).unwrap();
}

/// The current directory, its ancestors, the home directory (and its
/// ancestors) and `/`, however spelled: refused with and without
/// `--force`, nothing touched.
#[test]
fn the_current_home_and_root_directories_are_refused_even_with_force() {
    let base = scratch("protected");
    let home = base.join("home");
    let home_files = foreign(&home);
    let cwd = base.join("a/work");
    let cwd_files = foreign(&cwd);
    let up = base.join("a");
    let link_up = base.join("link-up");
    symlink(&up, &link_up).unwrap();
    let cases: Vec<(PathBuf, String)> = vec![
        (cwd.clone(), "is the current directory".into()),
        (".".into(), "is the current directory".into()),
        ("./".into(), "is the current directory".into()),
        ("../work".into(), "is the current directory".into()),
        (
            "..".into(),
            format!(
                "is an ancestor of the current directory ({})",
                cwd.display()
            ),
        ),
        (
            up.clone(),
            format!(
                "is an ancestor of the current directory ({})",
                cwd.display()
            ),
        ),
        (
            link_up.clone(),
            format!(
                "is a symlink to {}, which is an ancestor of the current directory",
                up.display()
            ),
        ),
        (home.clone(), "is the home directory".into()),
        ("/".into(), "is the root directory".into()),
    ];
    for (cmd, args) in COMMANDS {
        for (out, why) in &cases {
            for force in [false, true] {
                let o = run(args, out, force, &cwd, &home);
                let e = stderr(&o);
                assert_eq!(
                    o.status.code(),
                    Some(1),
                    "{cmd} {} force {force}: {e}",
                    out.display()
                );
                let want = format!("jcservo: error: --out {}: {why}", out.display());
                assert!(
                    e.contains(&want),
                    "{cmd} force {force}: `{e}` lacks `{want}`"
                );
                assert!(e.contains("not even with --force"), "{cmd}: {e}");
                assert!(
                    intact(&cwd_files) && intact(&home_files),
                    "{cmd} {}",
                    out.display()
                );
                assert_eq!(entries(&up), ["work"], "{cmd} wrote beside the cwd");
                assert_eq!(entries(&base), ["a", "home", "link-up"], "{cmd}");
            }
        }
    }
    std::fs::remove_dir_all(&base).unwrap();
}

/// Each command's own earlier output is replaced whole: directly, through a
/// symlink (the link stays, its target is the new output), and a foreign
/// directory with `--force`.
#[test]
fn a_previous_output_is_replaced_directly_and_through_a_link() {
    let base = scratch("replace");
    let home = base.join("home");
    std::fs::create_dir_all(&home).unwrap();
    for (cmd, args) in quick() {
        let out = base.join(format!("{cmd}-out"));
        let o = run(args, &out, false, &base, &home);
        assert!(o.status.success(), "{cmd}: {}", stderr(&o));
        assert_eq!(marker_command(&out), cmd);
        let first = entries(&out);
        // a file added since, then the same command again
        std::fs::write(out.join("added.txt"), "x").unwrap();
        let o = run(args, &out, false, &base, &home);
        assert!(o.status.success(), "{cmd} again: {}", stderr(&o));
        assert_eq!(entries(&out), first, "{cmd}: replaced whole");
        // through a symlink
        let link = base.join(format!("{cmd}-link"));
        symlink(&out, &link).unwrap();
        std::fs::write(out.join("added.txt"), "x").unwrap();
        let o = run(args, &link, false, &base, &home);
        assert!(o.status.success(), "{cmd} via link: {}", stderr(&o));
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(
            std::fs::read_link(&link).unwrap(),
            out,
            "{cmd}: the link is kept"
        );
        assert_eq!(entries(&out), first, "{cmd}: the target replaced");
        // a foreign directory, replaced because the user says so
        let dir = base.join(format!("{cmd}-foreign"));
        let files = foreign(&dir);
        let o = run(args, &dir, true, &base, &home);
        assert!(o.status.success(), "{cmd} --force: {}", stderr(&o));
        assert!(files.iter().all(|(p, _)| !p.exists()), "{cmd} --force");
        assert_eq!(marker_command(&dir), cmd);
    }
    // no temporary sibling is left by any of those runs
    let stray: Vec<String> = entries(&base)
        .into_iter()
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
    std::fs::remove_dir_all(&base).unwrap();
}

/// An empty directory is taken; a symlink that points nowhere is refused
/// with its target named; a file is not a directory.
#[test]
fn empty_directories_are_taken_and_dangling_links_and_files_refused() {
    let base = scratch("edge");
    let home = base.join("home");
    std::fs::create_dir_all(&home).unwrap();
    let (_, args) = COMMANDS[0];
    let empty = base.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = run(args, &empty, false, &base, &home);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(marker_command(&empty), "gen");
    let dangling = base.join("dangling");
    symlink(base.join("nowhere"), &dangling).unwrap();
    let o = run(args, &dangling, false, &base, &home);
    let want = format!(
        "--out {}: is a symlink to {}, which does not exist",
        dangling.display(),
        base.join("nowhere").display()
    );
    assert!(stderr(&o).contains(&want), "{}", stderr(&o));
    assert!(!base.join("nowhere").exists());
    let file = base.join("file.txt");
    std::fs::write(&file, "mine").unwrap();
    for force in [false, true] {
        let o = run(args, &file, force, &base, &home);
        let want = format!("--out {}: exists and is not a directory", file.display());
        assert!(stderr(&o).contains(&want), "{}", stderr(&o));
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    }
    std::fs::remove_dir_all(&base).unwrap();
}

/// Ctrl-C in the middle of a cosim that is streaming its VCD: the previous
/// output stays as it was, beside it one `.out.jcservo-tmp-PID`; the next
/// run removes that and replaces the output.
#[test]
fn a_cosim_interrupted_mid_write_leaves_the_old_output_and_one_temporary() {
    let base = scratch("killed");
    let out = base.join("out");
    let short = ["cosim", "--duration", "0.002", "--vcd-window", "none"];
    let o = run(&short, &out, false, &base, &base);
    assert!(o.status.success(), "{}", stderr(&o));
    let old_summary = std::fs::read(out.join("summary.json")).unwrap();
    let old_entries = entries(&out);

    // 20 ms of waveform is ≈ 100 MB: stop it once the VCD is a few MB in
    let mut child = bin()
        .args([
            "cosim",
            "--duration",
            "1",
            "--vcd-window",
            "0:0.02",
            "--out",
        ])
        .arg(&out)
        .current_dir(&base)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let tmp = base.join(format!(".out.jcservo-tmp-{}", child.id()));
    let vcd = tmp.join("cosim.vcd");
    let t0 = std::time::Instant::now();
    while std::fs::metadata(&vcd).map_or(0, |m| m.len()) < 2_000_000 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "cosim ended before it was interrupted"
        );
        assert!(
            t0.elapsed().as_secs() < 120,
            "no VCD growing in {}",
            tmp.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let status = child.wait().unwrap();
    assert!(!status.success(), "interrupted: {status:?}");

    assert_eq!(
        std::fs::read(out.join("summary.json")).unwrap(),
        old_summary
    );
    assert_eq!(entries(&out), old_entries, "the old output, whole");
    let tmp_name = tmp.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(
        entries(&base),
        [tmp_name, "out".to_string()],
        "one temporary beside it"
    );

    let o = run(&short, &out, false, &base, &base);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(entries(&base), ["out"], "the next run removed the leftover");
    assert_eq!(marker_command(&out), "cosim");
    std::fs::remove_dir_all(&base).unwrap();
}
