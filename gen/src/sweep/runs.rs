//! One run of a sweep: its command line, its execution in-process (the
//! same code as `jcservo cosim`/`step`, no files written) and its row.
//!
//! ```text
//!  Spec + i ──► params(i) ──► argv ["cosim", "--dob=…", …, "--out=DIR/runs/i"]
//!                                │ clap (the command's own parser and checks)
//!                                ▼
//!        cosim::summarise / step ──► summary.json's value ──► flatten ──► Row
//!                                                      criteria ──► pass, reason
//! ```
//!
//! # Rules
//! * A row's cells are text: numbers as Rust prints an `f64` (the shortest
//!   form that reads back exactly), booleans `true`/`false`, null empty,
//!   an array its length. Nested keys are joined with `.` (`latency.max_us`).
//! * The speed keys (`wall_s`, `cycles_per_s`, `realtime_factor`,
//!   `hdl.cycles_per_s`) are left out: a row depends only on the spec and i.
//! * `faults` is added: the number of fault events (cosim: a core fault, a
//!   firmware fault, DAC and bus errors; step: `fault`).
//! * A run that errors is a row with its reason; the sweep goes on.

use std::path::Path;

use clap::{CommandFactory, Parser};
use serde::{Deserialize, Serialize};
use serde_json::Value as Json;

use super::spec::{Command, Criterion, Spec, Value};

/// Keys left out of a row (they measure the machine, not the run).
const SPEED_KEYS: [&str; 4] = [
    "wall_s",
    "cycles_per_s",
    "realtime_factor",
    "hdl.cycles_per_s",
];

#[derive(Parser)]
#[command(no_binary_name = true)]
struct CosimCli {
    #[command(flatten)]
    a: crate::cosim::CosimArgs,
}

#[derive(Parser)]
#[command(no_binary_name = true)]
struct StepCli {
    #[command(flatten)]
    a: crate::step::StepArgs,
}

/// One finished run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Row {
    /// The run's index.
    pub i: usize,
    /// The swept parameters' values.
    pub params: Vec<(String, String)>,
    /// The summary, flattened (empty when the run errored).
    pub cells: Vec<(String, String)>,
    /// Every criterion held and the run did not error.
    pub pass: bool,
    /// Why not (empty when it passed).
    pub reason: String,
    /// The command line that repeats the run with its files.
    pub command: String,
}

impl Row {
    /// The cell of `key`, if the run has it.
    pub(crate) fn get(&self, key: &str) -> Option<&str> {
        self.cells
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// The long option names of `command`.
pub(crate) fn option_names(command: Command) -> Vec<String> {
    let cmd = match command {
        Command::Cosim => CosimCli::command(),
        Command::Step => StepCli::command(),
    };
    cmd.get_arguments()
        .filter_map(|a| a.get_long().map(str::to_string))
        .collect()
}

/// Checks that every option the spec names is one of the command's.
pub(crate) fn check_options(spec: &Spec) -> Result<(), String> {
    let known = option_names(spec.command);
    let tables = [
        ("base", spec.base.iter().map(|(n, _)| n).collect::<Vec<_>>()),
        ("grid", spec.grid.iter().map(|(n, _)| n).collect()),
        ("monte_carlo", spec.random.iter().map(|(n, _)| n).collect()),
    ];
    for (table, names) in tables {
        if let Some(n) = names.into_iter().find(|n| !known.contains(n)) {
            return Err(format!(
                "[{table}] {n}: not an option of jcservo {} (jcservo {} --help lists them)",
                spec.command.name(),
                spec.command.name()
            ));
        }
    }
    Ok(())
}

/// The argv of run i (without the binary's name), its output at `out`.
pub(crate) fn argv(spec: &Spec, params: &[(String, Value)], out: &Path) -> Vec<String> {
    let mut v = vec![spec.command.name().to_string()];
    for (name, val) in spec.base.iter().chain(params) {
        match val {
            Value::Text(t) => v.push(format!("--{name}={t}")),
            Value::Flag(true) => v.push(format!("--{name}")),
            Value::Flag(false) => {}
            Value::List(l) => v.extend(l.iter().map(|t| format!("--{name}={t}"))),
        }
    }
    v.push(format!("--out={}", out.display()));
    v
}

/// `argv` as a shell command line (`jcservo …`, arguments quoted where
/// they need it).
pub(crate) fn command_line(argv: &[String]) -> String {
    let quote = |a: &String| {
        let plain = a
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_=.:/+,@%".contains(c));
        if plain {
            a.clone()
        } else {
            format!("'{}'", a.replace('\'', "'\\''"))
        }
    };
    std::iter::once("jcservo".to_string())
        .chain(argv.iter().map(quote))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The first line of a clap error (its usage and help lines dropped).
fn clap_line(e: clap::Error) -> String {
    let text = e.to_string();
    let line = text.lines().next().unwrap_or_default();
    line.trim_start_matches("error: ").to_string()
}

/// Runs `argv` in-process and returns its summary as JSON.
pub(crate) fn execute(command: Command, argv: &[String]) -> Result<Json, String> {
    match command {
        Command::Cosim => {
            let a = CosimCli::try_parse_from(&argv[1..]).map_err(clap_line)?.a;
            let s = crate::cosim::summarise(&a)?;
            serde_json::to_value(s).map_err(|e| e.to_string())
        }
        Command::Step => {
            let a = StepCli::try_parse_from(&argv[1..]).map_err(clap_line)?.a;
            let cfg = crate::step::build_config(&a.run).map_err(|e| e.to_string())?;
            let tr = jcservo_testbench::closed_loop::run(&cfg).map_err(|e| e.to_string())?;
            let s = crate::step::LoopSummary::new(&a.run, &cfg, &tr);
            serde_json::to_value(s).map_err(|e| e.to_string())
        }
    }
}

/// `v` flattened into (key, text) cells, speed keys dropped, `faults` added.
pub(crate) fn flatten(v: &Json) -> Vec<(String, String)> {
    let mut out = Vec::new();
    walk("", v, &mut out);
    out.retain(|(k, _)| !SPEED_KEYS.contains(&k.as_str()));
    let n = |k: &str| v.pointer(k).map_or(0, |x| usize::from(!x.is_null()));
    let len = |k: &str| v.pointer(k).and_then(Json::as_array).map_or(0, Vec::len);
    let faults = if v.get("faults").is_some_and(Json::is_object) {
        n("/faults/core_fault_at")
            + n("/faults/firmware_fault_at")
            + len("/dac_errors")
            + len("/bus_errors")
    } else {
        usize::from(v.get("fault").and_then(Json::as_bool).unwrap_or(false))
    };
    out.push(("faults".into(), faults.to_string()));
    out
}

fn walk(prefix: &str, v: &Json, out: &mut Vec<(String, String)>) {
    match v {
        Json::Object(m) => {
            for (k, x) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                walk(&key, x, out);
            }
        }
        Json::Array(a) => out.push((prefix.to_string(), a.len().to_string())),
        Json::Null => out.push((prefix.to_string(), String::new())),
        Json::Bool(b) => out.push((prefix.to_string(), b.to_string())),
        Json::Number(n) => out.push((
            prefix.to_string(),
            n.as_f64().map_or_else(|| n.to_string(), |x| x.to_string()),
        )),
        Json::String(s) => out.push((prefix.to_string(), s.clone())),
    }
}

/// A cell as a number: a number, or a boolean as 0/1.
pub(crate) fn numeric(cell: &str) -> Option<f64> {
    match cell {
        "true" => Some(1.0),
        "false" => Some(0.0),
        c => c.parse().ok(),
    }
}

/// Whether `cells` pass `criteria`, and why not.
pub(crate) fn judge(cells: &[(String, String)], criteria: &[Criterion]) -> (bool, String) {
    let mut why = Vec::new();
    for c in criteria {
        let cell = cells
            .iter()
            .find(|(k, _)| *k == c.key)
            .map(|(_, v)| v.as_str());
        match cell.map(|x| (x, numeric(x))) {
            Some((_, Some(x))) if c.op.holds(x, c.bound) => {}
            Some((x, Some(_))) => why.push(format!("{} = {x} fails {}", c.key, c.text)),
            Some((x, None)) => why.push(format!(
                "{} is {} ({})",
                c.key,
                if x.is_empty() { "null" } else { "not a number" },
                c.text
            )),
            None => why.push(format!("{} missing ({})", c.key, c.text)),
        }
    }
    (why.is_empty(), why.join("; "))
}

/// Runs run i of `spec`; a kept run writes its whole output (as the
/// command would) into `kept_dir`, and its row is read from that.
pub(crate) fn run_one(spec: &Spec, i: usize, kept_dir: &Path) -> Row {
    let params = spec.params(i);
    // the command line repeats the run with its files in ./run-i
    let command = command_line(&argv(spec, &params, Path::new(&format!("run-{i}"))));
    let result = if spec.keep.contains(&i) {
        let args = argv(spec, &params, &kept_dir.join(format!("run-{i}")));
        execute_kept(spec.command, &args, &kept_dir.join(format!("run-{i}")))
    } else {
        execute(spec.command, &argv(spec, &params, Path::new("-")))
    };
    let params = params.iter().map(|(n, v)| (n.clone(), v.cell())).collect();
    match result {
        Ok(v) => {
            let cells = flatten(&v);
            let (pass, reason) = judge(&cells, &spec.criteria);
            Row {
                i,
                params,
                cells,
                pass,
                reason,
                command,
            }
        }
        Err(e) => Row {
            i,
            params,
            cells: Vec::new(),
            pass: false,
            reason: format!("error: {e}"),
            command,
        },
    }
}

/// Runs `argv` as the command itself (writing its files to `out`) and
/// reads back its `summary.json`.
fn execute_kept(command: Command, argv: &[String], out: &Path) -> Result<Json, String> {
    match command {
        Command::Cosim => {
            let a = CosimCli::try_parse_from(&argv[1..]).map_err(clap_line)?.a;
            crate::cosim::run_cosim(&a)?;
        }
        Command::Step => {
            let a = StepCli::try_parse_from(&argv[1..]).map_err(clap_line)?.a;
            crate::step::run_step(&a).map_err(|e| e.to_string())?;
        }
    }
    let text = std::fs::read_to_string(out.join("summary.json")).map_err(|e| e.to_string())?;
    serde_json::from_str(&text).map_err(|e| e.to_string())
}

/// The summary keys of the spec's base run (a 2 ms run of it on the model),
/// to check the criteria against before the sweep starts.
pub(crate) fn probe_keys(spec: &Spec) -> Result<Vec<String>, String> {
    let mut p = spec.clone();
    p.base.retain(|(n, _)| n != "duration" && n != "fpga");
    p.base
        .push(("duration".into(), Value::Text("0.002".into())));
    p.grid.retain(|(n, _)| n != "duration" && n != "fpga");
    p.random.retain(|(n, _)| n != "duration");
    let params = p.params(0);
    let args = argv(&p, &params, Path::new("probe"));
    let v = execute(p.command, &args).map_err(|e| format!("the base run: {e}"))?;
    Ok(flatten(&v).into_iter().map(|(k, _)| k).collect())
}

/// Criteria on keys the summary does not have are errors naming them.
pub(crate) fn check_criteria(spec: &Spec, keys: &[String]) -> Result<(), String> {
    match spec.criteria.iter().find(|c| !keys.contains(&c.key)) {
        Some(c) => Err(format!(
            "[criteria] {}: no such summary key (jcservo {}'s summary.json has e.g. {})",
            c.key,
            spec.command.name(),
            keys.iter().take(8).cloned().collect::<Vec<_>>().join(", ")
        )),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_summary_flattens_without_its_speed_and_with_its_faults() {
        let v: Json = serde_json::json!({
            "t_f": 0.25, "t_s1": null, "fault": false, "wall_s": 3.0,
            "latency": {"max_us": 12.5}, "dac_errors": [1, 2],
            "faults": {"core_fault_at": 0.3, "firmware_fault_at": null},
            "hdl": {"cycles_per_s": 9.0, "passed": true}
        });
        let cells = flatten(&v);
        let get = |k: &str| cells.iter().find(|(x, _)| x == k).map(|(_, v)| v.as_str());
        assert_eq!(get("t_f"), Some("0.25"));
        assert_eq!(get("t_s1"), Some(""));
        assert_eq!(get("latency.max_us"), Some("12.5"));
        assert_eq!(get("dac_errors"), Some("2"));
        assert_eq!(get("hdl.passed"), Some("true"));
        assert_eq!(get("wall_s"), None);
        assert_eq!(get("hdl.cycles_per_s"), None);
        // one core fault + two DAC errors
        assert_eq!(get("faults"), Some("3"));
    }

    #[test]
    fn criteria_pass_fail_and_say_why() {
        let spec = Spec::parse("[criteria]\nt_f = \"< 300 ms\"\nfaults = \"== 0\"\nt_s1 = \"> 0\"")
            .unwrap();
        let cells = |tf: &str, f: &str| {
            vec![
                ("t_f".to_string(), tf.to_string()),
                ("faults".to_string(), f.to_string()),
                ("t_s1".to_string(), "0.1".to_string()),
            ]
        };
        assert_eq!(
            judge(&cells("0.25", "0"), &spec.criteria),
            (true, String::new())
        );
        let (ok, why) = judge(&cells("0.35", "1"), &spec.criteria);
        assert!(!ok);
        assert_eq!(
            why,
            "faults = 1 fails faults == 0; t_f = 0.35 fails t_f < 300 ms"
        );
        let (ok, why) = judge(&cells("", "0"), &spec.criteria);
        assert!(!ok && why == "t_f is null (t_f < 300 ms)", "{why}");
    }

    #[test]
    fn command_lines_quote_what_the_shell_would_split() {
        let a: Vec<String> = ["cosim", "--dob=t1o2:650", "--fault=a b", "--out=x/run-3"]
            .map(String::from)
            .into();
        assert_eq!(
            command_line(&a),
            "jcservo cosim --dob=t1o2:650 '--fault=a b' --out=x/run-3"
        );
    }
}
