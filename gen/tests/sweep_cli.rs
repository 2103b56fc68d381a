//! `jcservo sweep` end to end: a grid × Monte Carlo sweep of short
//! co-simulations whole and in shards (by `--shard` and by Slurm's
//! variables) merged byte for byte; a run that errors is a row and the
//! sweep goes on; bad specs are refused naming the entry; a killed sweep
//! resumes with only its missing runs; the HDL on Verilator gives the
//! model's rows.

mod common;
use common::{bin, entries, scratch};

use std::path::Path;
use std::process::Output;

/// 2 observers (one unstable when sampled: every run of it errors) × 3
/// gains × 2 draws of latency and phase error, 0.2 s each.
const SPEC: &str = r#"
command = "cosim"
[base]
controller = "jctoc"
duration = 0.2
[grid]
dob = { values = ["t1o2:650", "idob:30000"] }
plant-b = { linspace = [150, 210, 3] }
[monte_carlo]
draws = 2
seed = 11
irq-latency = { uniform = [1e-6, 20e-6] }
phase-error = { normal = [0.1, 0.03] }
[criteria]
overshoot = "< 1 count"
faults = "== 0"
t_s1 = ["> 0", "< 150 ms"]
"#;

fn sweep(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = bin();
    c.arg("sweep").args(args).current_dir(dir);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn ok(o: &Output) -> String {
    let (so, se) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{so}\n{se}");
    so.into_owned()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn shards_merge_into_the_whole_sweep_byte_for_byte() {
    let d = scratch("shards");
    std::fs::write(d.join("s.toml"), SPEC).unwrap();
    let so = ok(&sweep(
        &d,
        &["s.toml", "--out", "whole", "--jobs", "2"],
        &[],
    ));
    assert!(
        so.contains("sweep: 12 runs of jcservo cosim, shard 0/1: 12 to run"),
        "{so}"
    );

    // results.csv: a row per run, the parameters, the keys, the verdict
    let csv = read(&d.join("whole/results.csv"));
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 13);
    let head: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(
        &head[..5],
        ["run", "dob", "plant-b", "irq-latency", "phase-error"]
    );
    assert_eq!(&head[head.len() - 3..], ["pass", "reason", "command"]);
    assert!(head.contains(&"t_f") && head.contains(&"faults") && !head.contains(&"wall_s"));
    // a key that repeats a parameter is the parameter's column alone
    assert!(!head.contains(&"plant_b") && head.iter().filter(|h| **h == "dob").count() == 1);
    // run 4: t1o2 (the first grid value), b = 210 (the third), draw 0
    assert!(lines[5].starts_with("4,t1o2:650,210,"), "{}", lines[5]);
    // the unstable observer: every run a row with the loop's own reason
    for l in &lines[7..] {
        assert!(
            l.contains(",idob:30000,")
                && l.contains(",false,error: ")
                && l.contains("unstable when sampled"),
            "{l}"
        );
    }
    let s: serde_json::Value = serde_json::from_str(&read(&d.join("whole/summary.json"))).unwrap();
    assert_eq!(
        (s["runs"].as_u64(), s["errors"].as_u64()),
        (Some(12), Some(6))
    );
    let t1o2 = s["groups"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["value"] == "t1o2:650")
        .unwrap();
    assert_eq!(t1o2["runs"].as_u64(), Some(6));
    assert_eq!(
        t1o2["passed"].as_u64(),
        Some(6),
        "t1o2 holds every criterion: {t1o2}"
    );
    let html = read(&d.join("whole/sweep.html"));
    assert!(html.contains("<svg") && html.contains("id=\"run-") && !html.contains("src=\"http"));

    // three shards: two by --shard, one by Slurm's array variables
    ok(&sweep(
        &d,
        &["s.toml", "--out", "s0", "--shard", "0/3", "--jobs", "1"],
        &[],
    ));
    ok(&sweep(
        &d,
        &["s.toml", "--out", "s1", "--shard", "1/3", "--jobs", "1"],
        &[],
    ));
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "7"),
        ("SLURM_ARRAY_TASK_MIN", "5"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
    ];
    let so = ok(&sweep(
        &d,
        &["s.toml", "--out", "s2", "--jobs", "1"],
        &slurm,
    ));
    assert!(so.contains("shard 2/3: 4 to run"), "{so}");
    let e = sweep(&d, &["merge", "s0", "s2", "--out", "m"], &[]);
    assert!(String::from_utf8_lossy(&e.stderr).contains("shard 1/3 is missing"));
    ok(&sweep(
        &d,
        &["merge", "s0", "s1", "s2", "--out", "merged"],
        &[],
    ));
    assert_eq!(entries(&d.join("merged")), entries(&d.join("whole")));
    for f in entries(&d.join("whole")) {
        assert_eq!(
            read(&d.join("merged").join(&f)),
            read(&d.join("whole").join(&f)),
            "{f}"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_specs_are_refused_naming_the_entry() {
    let d = scratch("bad");
    let cases = [
        (
            "[grid]\nk-jerk = { values = [1] }",
            "[grid] k-jerk: not an option of jcservo cosim",
        ),
        (
            "[monte_carlo]\ndraws = 3\nplant-b = { uniform = [200, 100] }",
            "[monte_carlo] plant-b: uniform lo 200 > hi 100",
        ),
        (
            "[grid]\nk = { linspace = [1, 2, 0] }",
            "[grid] k: linspace is [lo, hi, n]",
        ),
        (
            "[criteria]\nmax_error = \"< 5 counts\"",
            "[criteria] max_error: no such summary key",
        ),
        (
            "[base]\ndob = \"nope:1\"",
            "the base run: --dob `nope:1`: unknown observer",
        ),
    ];
    for (spec, want) in cases {
        std::fs::write(d.join("bad.toml"), spec).unwrap();
        let o = sweep(&d, &["bad.toml", "--out", "out"], &[]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{spec}: {e}");
        assert!(
            e.contains(&format!("bad.toml: {want}")),
            "{spec}: `{e}` lacks `{want}`"
        );
        assert_eq!(entries(&d), ["bad.toml"], "{spec}: nothing written");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_killed_sweep_resumes_with_only_its_missing_runs() {
    let d = scratch("resume");
    let spec = SPEC.replace("draws = 2", "draws = 5");
    std::fs::write(d.join("s.toml"), &spec).unwrap();
    let mut child = bin()
        .args(["sweep", "s.toml", "--out", "out", "--jobs", "1"])
        .current_dir(&d)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let journal = d.join(format!(".out.jcservo-tmp-{}/runs.jsonl", child.id()));
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < 4 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before it was killed"
        );
        assert!(t0.elapsed().as_secs() < 120);
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = read(&journal).lines().count();
    assert!(done < 30, "killed before the end: {done}");
    let so = ok(&sweep(&d, &["s.toml", "--out", "out", "--jobs", "2"], &[]));
    let resumed: usize = so
        .split(" resumed")
        .next()
        .and_then(|s| s.rsplit(", ").next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{so}"));
    assert!(
        resumed >= 4 && resumed >= done - 1,
        "resumed {resumed} of {done}: {so}"
    );
    assert!(so.contains(&format!("{} to run", 30 - resumed)), "{so}");
    assert_eq!(
        entries(&d),
        ["out", "s.toml"],
        "the killed run's stage was taken over"
    );
    ok(&sweep(
        &d,
        &["s.toml", "--out", "whole", "--jobs", "2"],
        &[],
    ));
    for f in ["results.csv", "summary.json", "runs.jsonl"] {
        assert_eq!(
            read(&d.join("out").join(f)),
            read(&d.join("whole").join(f)),
            "{f}"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_hdl_on_verilator_gives_the_models_rows() {
    let d = scratch("verilator");
    let spec = r#"
[base]
controller = "jctoc"
duration = 0.01
[grid]
fpga = { values = ["model", "verilator"] }
[criteria]
faults = "== 0"
"#;
    std::fs::write(d.join("v.toml"), spec).unwrap();
    ok(&sweep(&d, &["v.toml", "--out", "out", "--jobs", "1"], &[]));
    let csv = read(&d.join("out/results.csv"));
    let lines: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    let head = &lines[0];
    let (m, v) = (&lines[1], &lines[2]);
    assert_eq!((m[1], v[1]), ("model", "verilator"));
    let col = |k: &str| head.iter().position(|h| *h == k).unwrap();
    assert_eq!(v[col("hdl.passed")], "true");
    let own = |h: &str| h.starts_with("hdl.") || ["run", "fpga", "backend", "command"].contains(&h);
    for (j, h) in head.iter().enumerate().filter(|(_, h)| !own(h)) {
        assert_eq!(m[j], v[j], "{h}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_kept_run_writes_the_commands_whole_output() {
    let d = scratch("keep");
    let spec = "[base]\ncontroller = \"jctoc\"\nduration = 0.15\n[grid]\nk = { values = [1024, 2048] }\n[keep]\nruns = [1]\n";
    std::fs::write(d.join("k.toml"), spec).unwrap();
    ok(&sweep(&d, &["k.toml", "--out", "out", "--jobs", "1"], &[]));
    let run1 = d.join("out/runs/run-1");
    for f in ["summary.json", "trace.csv", "dac.png", ".jcservo-out"] {
        assert!(run1.join(f).is_file(), "{f}");
    }
    assert!(!d.join("out/runs/run-0").exists(), "only the kept run");
    // its row is its summary: k = 2048 switches earlier than k = 1024
    let s: serde_json::Value = serde_json::from_str(&read(&run1.join("summary.json"))).unwrap();
    assert_eq!(s["k"].as_f64(), Some(2048.0));
    let csv = read(&d.join("out/results.csv"));
    let lines: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    let col = lines[0].iter().position(|h| *h == "t_s1").unwrap();
    let t1: f64 = lines[2][col].parse().unwrap();
    assert!(
        (t1 - s["t_s1"].as_f64().unwrap()).abs() < 1e-12,
        "{t1} vs {}",
        s["t_s1"]
    );
    assert!(t1 < lines[1][col].parse::<f64>().unwrap());
    std::fs::remove_dir_all(&d).unwrap();
}
