//! `jcservo sweep`: thousands of co-simulations (or floating-loop steps)
//! over a grid and Monte Carlo draws of their options, judged by pass
//! criteria; on one machine (`--jobs`) or sharded over a cluster
//! (`--shard I/N`, Slurm job arrays, Kubernetes Indexed Jobs) and merged.
//!
//! ```text
//!  SPEC.toml ──► spec::Spec ──► runs::check_options, probe_keys/check_criteria
//!                   │
//!   shard I/N: runs i ≡ I (mod N) ──► rayon (--jobs) ──► runs::run_one(i) ──► Row
//!                   │                                         │ appended, flushed
//!                   ▼                                         ▼
//!  DIR ◄── commit ◄── .DIR.jcservo-tmp-PID/{runs.jsonl, sweep.toml, shard.txt}
//!                     └─ finish: results.csv, summary.json, sweep.html (rows read back)
//!  sweep merge DIR… ──► the shards' journals, checked complete ──► finish ──► OUT
//! ```
//!
//! # Rules
//! * The output goes through [`StagedDir`] like every command's; a killed
//!   sweep leaves its stage, and the same command with the same `--out`
//!   takes it over ([`StagedDir::resume`]) and runs only the runs its
//!   journal lacks (a different spec or shard starts afresh).
//! * Every run's row depends only on (spec, i); the files are written from
//!   the journal sorted by run, so `sweep merge` of the shards is
//!   byte-identical to the whole sweep (but for the kept runs' own files,
//!   whose `summary.json` carries the run's speed). A shard's directory also holds
//!   `shard.txt` (`I/N`), which merge reads and does not write.
//! * `--shard` defaults to Slurm's `SLURM_ARRAY_TASK_ID` (less
//!   `SLURM_ARRAY_TASK_MIN`) of `SLURM_ARRAY_TASK_COUNT`, else to
//!   Kubernetes' `JOB_COMPLETION_INDEX` of `JCSERVO_SHARDS`, else 0/1.
//! * Memory stays flat in the number of runs: no per-cycle data is kept
//!   (a run's summary becomes one journal line), except for the runs
//!   `[keep] runs` names, whose whole output goes to `DIR/runs/run-<i>/`.

pub(crate) mod criteria;
pub(crate) mod html;
pub(crate) mod results;
pub(crate) mod runs;
pub(crate) mod spec;

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

use crate::out::progress::Progress;
use crate::out::{json, Force, StagedDir};
use results::JOURNAL;
use runs::Row;
use spec::Spec;

/// The spec's copy in the sweep's directory.
const SPEC_COPY: &str = "sweep.toml";
/// A shard's `I/N` in its directory.
const SHARD_FILE: &str = "shard.txt";
/// Kept runs' directory.
const RUNS_DIR: &str = "runs";

/// `jcservo sweep` arguments.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub(crate) struct SweepArgs {
    /// `merge`: join the shards' directories.
    #[command(subcommand)]
    pub merge: Option<SweepCmd>,
    /// The sweep's spec (TOML; `docs/sweep.md` describes it).
    #[arg(value_name = "SPEC.toml", required = true)]
    pub spec: Option<PathBuf>,
    /// Output directory: created, or replaced atomically if jcservo wrote it;
    /// a killed sweep's is resumed.
    #[arg(long, value_name = "DIR", required = true)]
    pub out: Option<PathBuf>,
    /// Runs in parallel (0: one per core).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub jobs: usize,
    /// This shard's runs only: those i with i mod N = I.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Replacing a directory jcservo did not write.
    #[command(flatten)]
    pub force: Force,
}

/// `jcservo sweep merge`.
#[derive(clap::Subcommand, Debug)]
pub(crate) enum SweepCmd {
    /// Join the directories of a sharded sweep into one, byte-identical to
    /// the sweep run whole.
    Merge(MergeArgs),
}

/// `jcservo sweep merge` arguments.
#[derive(clap::Args, Debug)]
pub(crate) struct MergeArgs {
    /// The shards' output directories.
    #[arg(value_name = "DIR", required = true)]
    pub dirs: Vec<PathBuf>,
    /// The merged sweep's directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replacing a directory jcservo did not write.
    #[command(flatten)]
    pub force: Force,
}

/// `I/N`, checked.
pub(crate) fn parse_shard(text: &str, what: &str) -> Result<(usize, usize), String> {
    let form = || format!("{what}: expected I/N with 0 <= I < N, got `{text}`");
    let (i, n) = text.split_once('/').ok_or_else(form)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| form())?,
        n.trim().parse().map_err(|_| form())?,
    );
    if n == 0 || i >= n {
        return Err(form());
    }
    Ok((i, n))
}

/// The shard: `--shard`, else Slurm's or Kubernetes' variables, else 0/1.
pub(crate) fn shard_of(
    arg: Option<&str>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(usize, usize), String> {
    if let Some(a) = arg {
        return parse_shard(a, "--shard");
    }
    let num = |name: &str| -> Result<Option<usize>, String> {
        env(name)
            .map(|v| {
                v.trim()
                    .parse()
                    .map_err(|_| format!("{name}: `{v}` is not a whole number"))
            })
            .transpose()
    };
    if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
        let count = num("SLURM_ARRAY_TASK_COUNT")?
            .ok_or("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not")?;
        let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let i = id
            .checked_sub(min)
            .ok_or("SLURM_ARRAY_TASK_ID < SLURM_ARRAY_TASK_MIN")?;
        return parse_shard(
            &format!("{i}/{count}"),
            "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT",
        );
    }
    if let Some(i) = num("JOB_COMPLETION_INDEX")? {
        let n = num("JCSERVO_SHARDS")?.ok_or(
            "JOB_COMPLETION_INDEX is set but JCSERVO_SHARDS (the Job's completions) is not",
        )?;
        return parse_shard(&format!("{i}/{n}"), "JOB_COMPLETION_INDEX/JCSERVO_SHARDS");
    }
    Ok((0, 1))
}

/// Reads and checks a spec file, including what only the command knows
/// (option names, the criteria's keys).
fn load(path: &Path) -> Result<(String, Spec), String> {
    let at = |e: String| format!("{}: {e}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| at(e.to_string()))?;
    let spec = Spec::parse(&text).map_err(at)?;
    runs::check_options(&spec).map_err(at)?;
    let keys = runs::probe_keys(&spec).map_err(at)?;
    runs::check_criteria(&spec, &keys).map_err(at)?;
    Ok((text, spec))
}

/// Runs `jcservo sweep` (or `sweep merge`).
pub(crate) fn run_sweep(a: &SweepArgs) -> Result<(), String> {
    if let Some(SweepCmd::Merge(m)) = &a.merge {
        return merge(m);
    }
    let (spec_path, out) = match (&a.spec, &a.out) {
        (Some(s), Some(o)) => (s, o),
        _ => return Err("sweep: SPEC.toml and --out are required".into()),
    };
    let (text, spec) = load(spec_path)?;
    let env = |k: &str| std::env::var(k).ok();
    let (shard, shards) = shard_of(a.shard.as_deref(), &env)?;
    let io = |e: &dyn std::fmt::Display| format!("--out {}: {e}", out.display());
    let (stage, adopted) = StagedDir::resume(out, "sweep", a.force.force).map_err(|e| io(&e))?;
    let shard_text = (shards > 1).then(|| format!("{shard}/{shards}\n"));
    let done = resumable(&stage, adopted, &text, shard_text.as_deref()).map_err(|e| io(&e))?;
    stage.write(SPEC_COPY, &text).map_err(|e| io(&e))?;
    if let Some(t) = &shard_text {
        stage.write(SHARD_FILE, t).map_err(|e| io(&e))?;
    }
    let mine: Vec<usize> = (shard..spec.runs()).step_by(shards).collect();
    let todo: Vec<usize> = mine.iter().copied().filter(|i| !done.contains(i)).collect();
    let jobs = if a.jobs == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        a.jobs
    };
    println!(
        "sweep: {} runs of jcservo {}, shard {shard}/{shards}: {} to run, {} resumed, {jobs} jobs",
        spec.runs(),
        spec.command.name(),
        todo.len(),
        mine.len() - todo.len()
    );
    let start = Instant::now();
    execute(&spec, &stage, &todo, jobs).map_err(|e| io(&e))?;
    let wall = start.elapsed().as_secs_f64();
    let rows = journal_rows(&stage).map_err(|e| io(&e))?;
    let rows: Vec<Row> = rows.into_iter().filter(|r| r.i % shards == shard).collect();
    if rows.len() != mine.len() {
        return Err(io(&format!(
            "{} of {} runs in the journal",
            rows.len(),
            mine.len()
        )));
    }
    let s = finish(&stage, &spec, &rows).map_err(|e| io(&e))?;
    let dest = stage.commit().map_err(|e| io(&e))?;
    let rate = todo.len() as f64 / wall.max(1e-9);
    println!(
        "{} runs in {wall:.1} s: {rate:.2} runs/s, {:.2} runs/s per job; {} passed ({:.1} %), {} errored",
        todo.len(),
        rate / jobs as f64,
        s.passed,
        100.0 * s.yield_,
        s.errors
    );
    println!("wrote {}", dest.display());
    Ok(())
}

/// The runs already in an adopted stage's journal, if it was made by the
/// same spec and shard; otherwise the stage is emptied of them.
fn resumable(
    stage: &StagedDir,
    adopted: bool,
    text: &str,
    shard: Option<&str>,
) -> std::io::Result<Vec<usize>> {
    let read = |name: &str| -> std::io::Result<String> {
        Ok(std::fs::read_to_string(stage.path(name)?).unwrap_or_default())
    };
    if adopted {
        let same_spec = read(SPEC_COPY)? == text;
        let same_shard = read(SHARD_FILE)? == shard.unwrap_or("");
        if same_spec && same_shard {
            return Ok(journal_rows(stage)?.iter().map(|r| r.i).collect());
        }
        println!(
            "sweep: the interrupted sweep in --out had another spec or shard: starting afresh"
        );
    }
    for f in [JOURNAL, SHARD_FILE] {
        let p = stage.path(f)?;
        if p.exists() {
            std::fs::remove_file(p)?;
        }
    }
    let runs = stage.path(RUNS_DIR)?;
    if runs.exists() {
        std::fs::remove_dir_all(runs)?;
    }
    Ok(Vec::new())
}

/// The journal's rows (none when there is no journal).
fn journal_rows(stage: &StagedDir) -> std::io::Result<Vec<Row>> {
    match std::fs::read_to_string(stage.path(JOURNAL)?) {
        Ok(t) => Ok(results::read_journal(&t)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(e),
    }
}

/// Runs `todo` on `jobs` threads, each row appended to the journal as it
/// finishes, with a progress bar and its ETA.
fn execute(spec: &Spec, stage: &StagedDir, todo: &[usize], jobs: usize) -> std::io::Result<()> {
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(stage.path(JOURNAL)?)?;
    let journal = Mutex::new(file);
    let kept = stage.path(RUNS_DIR)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(std::io::Error::other)?;
    let bar = Progress::items("runs", todo.len());
    pool.install(|| {
        todo.par_iter().try_for_each(|&i| {
            let row = runs::run_one(spec, i, &kept);
            let line = results::journal_line(&row);
            let mut f = journal.lock().unwrap_or_else(|p| p.into_inner());
            results::append(&mut f, &line)?;
            bar.inc(&format!("run {i}"));
            Ok(())
        })
    })
}

/// Writes the files of a finished sweep (or shard) from `rows`, the
/// journal rewritten in run order.
fn finish(stage: &StagedDir, spec: &Spec, rows: &[Row]) -> std::io::Result<results::Summary> {
    let keys = results::keys(rows);
    let s = results::summary(spec, rows, &keys);
    let journal: String = rows.iter().map(results::journal_line).collect();
    stage.write(JOURNAL, journal)?;
    stage.write("results.csv", results::csv(spec, rows, &keys))?;
    stage.write(
        "summary.json",
        json::to_pretty(&s).map_err(std::io::Error::other)?,
    )?;
    stage.write("sweep.html", html::page(spec, rows, &keys, &s))?;
    Ok(s)
}

/// `jcservo sweep merge DIR… --out OUT`.
fn merge(m: &MergeArgs) -> Result<(), String> {
    let mut text = None;
    let mut rows = Vec::new();
    let mut shards = Vec::new();
    for d in &m.dirs {
        let name = |f: &str| d.join(f);
        let t = std::fs::read_to_string(name(SPEC_COPY))
            .map_err(|e| format!("{}: {e}", name(SPEC_COPY).display()))?;
        match &text {
            None => text = Some(t),
            Some(first) if *first != t => {
                return Err(format!(
                    "{}: another spec than {}",
                    d.display(),
                    m.dirs[0].display()
                ))
            }
            Some(_) => {}
        }
        let sh = std::fs::read_to_string(name(SHARD_FILE)).unwrap_or_else(|_| "0/1".into());
        shards.push((
            parse_shard(sh.trim(), &name(SHARD_FILE).display().to_string())?,
            d.clone(),
        ));
        let j = std::fs::read_to_string(name(JOURNAL))
            .map_err(|e| format!("{}: {e}", name(JOURNAL).display()))?;
        rows.extend(results::read_journal(&j));
    }
    let text = text.ok_or("sweep merge: no directory")?;
    let spec = Spec::parse(&text).map_err(|e| format!("{SPEC_COPY}: {e}"))?;
    check_shards(&shards)?;
    rows.sort_by_key(|r| r.i);
    let missing: Vec<usize> = (0..spec.runs())
        .filter(|i| rows.binary_search_by_key(i, |r| r.i).is_err())
        .collect();
    if !missing.is_empty() || rows.len() != spec.runs() {
        return Err(format!(
            "sweep merge: {} of {} runs present; missing e.g. {:?}",
            rows.len(),
            spec.runs(),
            &missing[..missing.len().min(5)]
        ));
    }
    let io = |e: &dyn std::fmt::Display| format!("--out {}: {e}", m.out.display());
    let stage = StagedDir::new(&m.out, "sweep", m.force.force).map_err(|e| io(&e))?;
    stage.write(SPEC_COPY, &text).map_err(|e| io(&e))?;
    for (_, d) in &shards {
        copy_tree(
            &d.join(RUNS_DIR),
            &stage.path(RUNS_DIR).map_err(|e| io(&e))?,
        )
        .map_err(|e| io(&e))?;
    }
    let s = finish(&stage, &spec, &rows).map_err(|e| io(&e))?;
    let dest = stage.commit().map_err(|e| io(&e))?;
    println!(
        "merged {} shards: {} runs, {} passed ({:.1} %); wrote {}",
        shards.len(),
        s.runs,
        s.passed,
        100.0 * s.yield_,
        dest.display()
    );
    Ok(())
}

/// The shards are 0..N of one N, each once.
fn check_shards(shards: &[((usize, usize), PathBuf)]) -> Result<(), String> {
    let n = shards[0].0 .1;
    let mut seen = vec![false; n];
    for ((i, k), d) in shards {
        if *k != n {
            return Err(format!(
                "{}: shard {i}/{k}, the others are of {n}",
                d.display()
            ));
        }
        if std::mem::replace(&mut seen[*i], true) {
            return Err(format!("{}: shard {i}/{n} given twice", d.display()));
        }
    }
    match seen.iter().position(|s| !s) {
        Some(i) => Err(format!("sweep merge: shard {i}/{n} is missing")),
        None => Ok(()),
    }
}

/// Copies the tree `from` (if it exists) into `to`; symlinks are not followed.
fn copy_tree(from: &Path, to: &Path) -> std::io::Result<()> {
    if !from.is_dir() {
        return Ok(());
    }
    std::fs::create_dir_all(to)?;
    for e in std::fs::read_dir(from)? {
        let e = e?;
        let t = e.file_type()?;
        if t.is_dir() {
            copy_tree(&e.path(), &to.join(e.file_name()))?;
        } else if t.is_file() {
            std::fs::copy(e.path(), to.join(e.file_name()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shard_comes_from_the_flag_slurm_or_kubernetes() {
        let none = |_: &str| None;
        assert_eq!(shard_of(None, &none), Ok((0, 1)));
        assert_eq!(shard_of(Some("2/4"), &none), Ok((2, 4)));
        assert!(shard_of(Some("4/4"), &none)
            .unwrap_err()
            .contains("--shard: expected I/N"));
        let slurm = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("5".to_string()),
            "SLURM_ARRAY_TASK_MIN" => Some("4".to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
            _ => None,
        };
        assert_eq!(shard_of(None, &slurm), Ok((1, 4)));
        let k8s = |k: &str| (k == "JOB_COMPLETION_INDEX").then(|| "3".to_string());
        assert!(shard_of(None, &k8s).unwrap_err().contains("JCSERVO_SHARDS"));
        let k8s = |k: &str| match k {
            "JOB_COMPLETION_INDEX" => Some("3".to_string()),
            "JCSERVO_SHARDS" => Some("8".to_string()),
            _ => None,
        };
        assert_eq!(shard_of(None, &k8s), Ok((3, 8)));
    }
}
