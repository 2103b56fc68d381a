//! `jcservo step`: the library entry point (`step::run_step`, compiled here
//! from the crate's sources) and the built binary.

mod common;
use common::{bin, entries, is_png, scratch, summary};

#[allow(dead_code)]
#[path = "../src/out/mod.rs"]
mod out;
#[allow(dead_code)]
#[path = "../src/step/mod.rs"]
mod step;

use clap::Parser;
use std::path::Path;

const TS: f64 = 8192.0 / 90.0e6;

#[derive(Parser)]
struct Wrap {
    #[command(flatten)]
    a: step::StepArgs,
}

fn args(list: &[&str], out: &Path) -> step::StepArgs {
    let mut v = vec!["jcservo-step".to_string()];
    v.extend(list.iter().map(|s| s.to_string()));
    v.push("--out".into());
    v.push(out.display().to_string());
    Wrap::try_parse_from(v).unwrap().a
}

const KEYS: [&str; 13] = [
    "t_s1",
    "t_s2",
    "t_f",
    "settling_2pct",
    "max_abs_u_star",
    "overshoot",
    "max_abs_jerk",
    "itse",
    "itae",
    "ci_500",
    "ci_1000",
    "ci_2000",
    "max_ss_error",
];

#[test]
fn jctoc_run_writes_csv_summary_and_plots() {
    let base = scratch("jctoc");
    let out = base.join("out");
    step::run_step(&args(&["--controller", "jctoc"], &out)).unwrap();
    assert_eq!(
        entries(&out),
        [
            ".jcservo-out",
            "effort.png",
            "error.png",
            "summary.json",
            "switching.png",
            "trace.csv"
        ]
    );
    for f in ["effort.png", "error.png", "switching.png"] {
        assert!(is_png(&out.join(f)), "{f}");
    }
    let s = summary(&out);
    for k in KEYS {
        assert!(s.get(k).is_some(), "summary.json lacks {k}");
    }
    // Table 3-1, k = 1024, r = 2: t_s1 = (r/2k)^⅓, t_s2 = 3 t_s1
    let ts1 = (2.0f64 / 2048.0).cbrt();
    let t_s1 = s["t_s1"].as_f64().unwrap();
    let t_s2 = s["t_s2"].as_f64().unwrap();
    assert!((t_s1 - ts1).abs() < 5.0 * TS, "t_s1 {t_s1}");
    assert!((t_s2 - 3.0 * ts1).abs() < 5.0 * TS, "t_s2 {t_s2}");
    // peak u* = k·t_s1/b (SPEC §3)
    let u = s["max_abs_u_star"].as_f64().unwrap();
    let want = 1024.0 * ts1 / 180.5;
    assert!((u - want).abs() < 0.02 * want, "max u* {u} vs {want}");
    assert!(s["overshoot"].as_f64().unwrap() >= 0.0);
    // 0.6 s run: nothing after 1.2 s, so no steady-state error
    assert!(s["max_ss_error"].is_null());
    assert_eq!(s["samples"].as_u64().unwrap(), (0.6 / TS).round() as u64);

    // The CSV holds every signal; ITSE from its columns agrees.
    let text = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    for c in [
        "t", "theta", "e1", "u_star", "u", "d_hat", "rho", "E1", "E2", "S",
    ] {
        assert!(head.contains(&c), "CSV lacks {c}");
    }
    let (it, ie) = (
        head.iter().position(|h| *h == "t").unwrap(),
        head.iter().position(|h| *h == "e1").unwrap(),
    );
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[it].parse().unwrap(), f[ie].parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len() as u64, s["samples"].as_u64().unwrap());
    let mut itse = 0.0;
    for w in rows.windows(2) {
        let (t0, e0) = w[0];
        let (t1, e1) = w[1];
        itse += 0.5 * (t0 * e0 * e0 + t1 * e1 * e1) * (t1 - t0);
    }
    let got = s["itse"].as_f64().unwrap();
    assert!((got - itse).abs() < 1e-9 * itse.max(1.0), "{got} vs {itse}");
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn pd_run_reports_null_for_jerk_reversals() {
    let base = scratch("pd");
    let out = base.join("out");
    step::run_step(&args(&["--controller", "pd", "--wpd", "18.5"], &out)).unwrap();
    let s = summary(&out);
    assert!(
        s["t_s1"].is_null() && s["t_s2"].is_null(),
        "PD has no jerk reversals"
    );
    // Exp 3-1: PD with ω_pd = 18.5 settles (2 %) in 0.33 s like JCTOC
    let st = s["settling_2pct"].as_f64().unwrap();
    assert!((st - 0.33).abs() < 0.05 * 0.33, "settling {st}");
    assert!(!out.join("switching.png").exists());
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn disturbed_run_with_observer_has_steady_state_figures() {
    let base = scratch("dob");
    let out = base.join("out");
    let a = args(
        &[
            "--controller",
            "jctoc",
            "--dob",
            "imp:45:20pi",
            "--disturbance",
            "triangle:10:0.2:-0.2",
        ],
        &out,
    );
    step::run_step(&a).unwrap();
    let s = summary(&out);
    assert_eq!(s["dob"], "imp:45:20pi");
    assert!(s["duration"].as_f64().unwrap() >= 2.0);
    let mss = s["max_ss_error"].as_f64().unwrap();
    // the IMP observer removes the 10 Hz triangle: a few counts at most
    assert!(
        mss < 20.0 * 2.0 * std::f64::consts::PI / 262144.0,
        "max ss error {mss}"
    );
    assert!(s["ci_500"].as_f64().unwrap() > 0.0);
    assert!(is_png(&out.join("spectrum.png")));
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn bad_arguments_fail_clearly_and_write_nothing() {
    let base = scratch("bad");
    let out = base.join("out");
    let cases: [(&[&str], &str); 7] = [
        (
            &["--controller", "jctoc", "--dob", "imp:45:abc"],
            "w = `abc` is not a number",
        ),
        (
            &["--controller", "jctoc", "--dob", "t1o2:-3"],
            "wn (observer bandwidth) must be finite and > 0",
        ),
        (
            &[
                "--controller",
                "jctoc",
                "--disturbance",
                "triangle:10:x:-0.2",
            ],
            "triangle AMP = `x`",
        ),
        (
            &["--controller", "jctoc", "--k", "-5"],
            "--k (admissible jerk) must be finite and > 0",
        ),
        (
            &["--controller", "jctoc", "--duration", "0"],
            "--duration must be finite and in (0, 3600]",
        ),
        (
            &["--controller", "jctoc", "--wpd", "10"],
            "--wpd is only used by --controller pd",
        ),
        // passes the range checks, refused by the observer when the loop starts
        (
            &["--controller", "jctoc", "--dob", "idob:30000"],
            "unstable when sampled",
        ),
    ];
    for (list, msg) in cases {
        let e = step::run_step(&args(list, &out)).unwrap_err().to_string();
        assert!(e.contains(msg), "{list:?}: `{e}` lacks `{msg}`");
        assert!(
            entries(&base).is_empty(),
            "{list:?} left {:?}",
            entries(&base)
        );
    }
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn failure_keeps_the_old_output_and_success_replaces_it() {
    let base = scratch("replace");
    let out = base.join("out");
    // a previous output of step, with a file added since
    step::run_step(&args(&["--controller", "toc2", "--duration", "0.1"], &out)).unwrap();
    std::fs::write(out.join("old.txt"), "keep").unwrap();
    let before = entries(&out);
    assert!(step::run_step(&args(&["--controller", "pd", "--k", "3"], &out)).is_err());
    assert_eq!(entries(&out), before);
    step::run_step(&args(&["--controller", "toc2", "--duration", "0.2"], &out)).unwrap();
    assert!(!out.join("old.txt").exists());
    assert!(out.join("summary.json").exists());
    assert_eq!(entries(&base), ["out"], "no staging directory left");
    std::fs::remove_dir_all(&base).unwrap();
}

/// The help as a `step` subcommand shows (the way main.rs wires it).
#[test]
fn subcommand_help_documents_the_syntax() {
    #[derive(Parser)]
    struct Cli {
        #[command(subcommand)]
        cmd: Cmd,
    }
    #[derive(clap::Subcommand)]
    enum Cmd {
        Step(step::StepArgs),
    }
    let e = match Cli::try_parse_from(["jcservo", "step", "--help"]) {
        Err(e) => e,
        Ok(_) => panic!("--help must not parse as a run"),
    };
    assert_eq!(e.kind(), clap::error::ErrorKind::DisplayHelp);
    let text = e.to_string();
    for s in [
        "--controller",
        "--dob",
        "triangle:FREQ:AMP:OFFSET",
        "coulomb:FC",
        "imp:45:20pi",
    ] {
        assert!(text.contains(s), "help lacks {s}");
    }
    // a missing --out is an error, not a run
    assert!(Cli::try_parse_from(["jcservo", "step", "--controller", "pd"]).is_err());
}

// ---------------------------------------------------------------------------
// The binary (needs `jcservo step` wired in main.rs)
// ---------------------------------------------------------------------------

#[test]
fn binary_help_documents_the_syntax() {
    let o = bin().args(["step", "--help"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    for s in [
        "--controller",
        "--dob",
        "triangle:FREQ:AMP:OFFSET",
        "coulomb:FC",
        "imp:45:20pi",
    ] {
        assert!(text.contains(s), "help lacks {s}");
    }
}

#[test]
fn binary_bad_argument_exits_non_zero_with_message() {
    let base = scratch("binbad");
    let out = base.join("out");
    let o = bin()
        .args(["step", "--controller", "jctoc", "--dob", "bogus:1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unknown observer `bogus`"), "{err}");
    assert!(entries(&base).is_empty());
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn binary_run_writes_the_output() {
    let base = scratch("binok");
    let out = base.join("out");
    let o = bin()
        .args([
            "step",
            "--controller",
            "jctoc",
            "--k",
            "2048",
            "--duration",
            "0.4",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    // Table 3-1, k = 2048: t_s1 = 0.0787 s
    let t_s1 = s["t_s1"].as_f64().unwrap();
    assert!((t_s1 - (2.0f64 / 4096.0).cbrt()).abs() < 5.0 * TS, "{t_s1}");
    std::fs::remove_dir_all(&base).unwrap();
}
