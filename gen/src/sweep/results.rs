//! What a sweep writes from its rows: `results.csv`, `summary.json` and
//! the journal `runs.jsonl`. The rows are always read back from a journal
//! (a whole run's, or the shards' in `sweep merge`), sorted by run, so a
//! merged sweep is byte-identical to the same sweep run whole.
//!
//! # Rules
//! * `results.csv`: `run`, the swept parameters, every other summary key
//!   (in the order the first run that has it gives; a key that repeats a
//!   parameter, `plant_b` for `plant-b`, is left to the parameter's
//!   column), `pass`, `reason`, `command`.
//!   A cell holding a comma, a quote or a line break is quoted (RFC 4180).
//! * `summary.json`: the runs, how many passed, errored, the yield; per
//!   criterion its yield and its worst run (largest value for `<`/`<=`/
//!   `==`/`!=`, smallest for `>`/`>=`); per numeric key the runs with its
//!   smallest and largest value.

use std::collections::BTreeSet;
use std::io::{BufRead, Write};

use serde::Serialize;

use super::runs::{numeric, Row};
use super::spec::Spec;

/// The journal's name in a sweep's directory.
pub(crate) const JOURNAL: &str = "runs.jsonl";

/// Reads the rows of a journal; a last line cut short (a killed run) is
/// dropped, as is any run a later line repeats.
pub(crate) fn read_journal(text: &str) -> Vec<Row> {
    let mut rows: Vec<Row> = text
        .as_bytes()
        .lines()
        .map_while(Result::ok)
        .filter_map(|l| serde_json::from_str(&l).ok())
        .collect();
    rows.sort_by_key(|r| r.i);
    rows.dedup_by_key(|r| r.i);
    rows
}

/// One journal line.
pub(crate) fn journal_line(r: &Row) -> String {
    let mut s = serde_json::to_string(r).expect("a row serialises");
    s.push('\n');
    s
}

/// The summary keys of `rows`, in the order they first appear.
pub(crate) fn keys(rows: &[Row]) -> Vec<String> {
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for r in rows {
        for (k, _) in &r.cells {
            if seen.insert(k.clone()) {
                out.push(k.clone());
            }
        }
    }
    out
}

fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The summary keys that get a column of their own: those that do not
/// repeat a swept parameter (`plant_b` beside `plant-b`).
pub(crate) fn own_keys(spec: &Spec, keys: &[String]) -> Vec<String> {
    let swept = spec.swept();
    keys.iter()
        .filter(|k| !swept.iter().any(|p| p == *k || p.replace('-', "_") == **k))
        .cloned()
        .collect()
}

/// `results.csv`.
pub(crate) fn csv(spec: &Spec, rows: &[Row], keys: &[String]) -> String {
    let swept = spec.swept();
    let keys = &own_keys(spec, keys);
    let mut head = vec!["run".to_string()];
    head.extend(swept.iter().cloned());
    head.extend(keys.iter().cloned());
    head.extend(["pass", "reason", "command"].map(String::from));
    let mut out = String::new();
    out.push_str(
        &head
            .iter()
            .map(|h| csv_cell(h))
            .collect::<Vec<_>>()
            .join(","),
    );
    out.push('\n');
    for r in rows {
        let mut cells = vec![r.i.to_string()];
        cells.extend(r.params.iter().map(|(_, v)| v.clone()));
        cells.extend(
            keys.iter()
                .map(|k| r.get(k).unwrap_or_default().to_string()),
        );
        cells.push(r.pass.to_string());
        cells.push(r.reason.clone());
        cells.push(r.command.clone());
        out.push_str(
            &cells
                .iter()
                .map(|c| csv_cell(c))
                .collect::<Vec<_>>()
                .join(","),
        );
        out.push('\n');
    }
    out
}

/// A run and its value of a key.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct At {
    /// The run.
    pub run: usize,
    /// Its value.
    pub value: f64,
}

/// One criterion's outcome over the sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct CriterionYield {
    /// As written.
    pub criterion: String,
    /// Runs that met it.
    pub passed: usize,
    /// passed / runs.
    #[serde(rename = "yield")]
    pub yield_: f64,
    /// The worst run (None: no run has a number for the key).
    pub worst: Option<At>,
}

/// A numeric key's extremes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct Extremes {
    /// The key.
    pub key: String,
    /// The smallest value and its run.
    pub min: At,
    /// The largest value and its run.
    pub max: At,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct Summary {
    /// `cosim` or `step`.
    pub command: String,
    /// Runs in the sweep.
    pub runs: usize,
    /// Runs that met every criterion.
    pub passed: usize,
    /// Runs that errored.
    pub errors: usize,
    /// passed / runs.
    #[serde(rename = "yield")]
    pub yield_: f64,
    /// Per criterion.
    pub criteria: Vec<CriterionYield>,
    /// Per value of each grid parameter: its runs' yields.
    pub groups: Vec<Group>,
    /// Per numeric key.
    pub extremes: Vec<Extremes>,
}

/// The runs of one grid value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct Group {
    /// The grid parameter.
    pub param: String,
    /// Its value.
    pub value: String,
    /// Runs with it.
    pub runs: usize,
    /// Of those, the runs that met every criterion.
    pub passed: usize,
    /// Per criterion, over those runs.
    pub criteria: Vec<CriterionYield>,
}

/// The values of `key` over `rows`, with their runs.
pub(crate) fn values<'a>(rows: impl IntoIterator<Item = &'a Row>, key: &str) -> Vec<At> {
    rows.into_iter()
        .filter_map(|r| {
            let v = numeric(r.get(key)?)?;
            v.is_finite().then_some(At { run: r.i, value: v })
        })
        .collect()
}

/// The summary of `rows` against `spec`.
pub(crate) fn summary(spec: &Spec, rows: &[Row], keys: &[String]) -> Summary {
    let n = rows.len();
    let ratio = |k: usize| if n == 0 { 0.0 } else { k as f64 / n as f64 };
    let passed = rows.iter().filter(|r| r.pass).count();
    let criteria = yields(spec, &rows.iter().collect::<Vec<_>>());
    let groups = spec
        .grid
        .iter()
        .flat_map(|(p, vals)| vals.iter().map(move |v| (p, v.cell())))
        .map(|(p, v)| {
            let mine: Vec<&Row> = rows
                .iter()
                .filter(|r| r.params.iter().any(|(n, x)| n == p && *x == v))
                .collect();
            Group {
                param: p.clone(),
                runs: mine.len(),
                passed: mine.iter().filter(|r| r.pass).count(),
                criteria: yields(spec, &mine),
                value: v,
            }
        })
        .collect();
    let extremes = keys
        .iter()
        .filter_map(|k| {
            let v = values(rows, k);
            let min = v.iter().min_by(|a, b| a.value.total_cmp(&b.value))?;
            let max = v.iter().rev().max_by(|a, b| a.value.total_cmp(&b.value))?;
            Some(Extremes {
                key: k.clone(),
                min: min.clone(),
                max: max.clone(),
            })
        })
        .collect();
    Summary {
        command: spec.command.name().to_string(),
        runs: n,
        passed,
        errors: rows.iter().filter(|r| r.cells.is_empty()).count(),
        yield_: ratio(passed),
        criteria,
        groups,
        extremes,
    }
}

/// Each criterion's yield and worst run over `rows`.
fn yields(spec: &Spec, rows: &[&Row]) -> Vec<CriterionYield> {
    let n = rows.len();
    spec.criteria
        .iter()
        .map(|c| {
            let ok = rows
                .iter()
                .filter(|r| {
                    r.get(&c.key)
                        .and_then(numeric)
                        .is_some_and(|x| c.op.holds(x, c.bound))
                })
                .count();
            let vals = values(rows.iter().copied(), &c.key);
            let pick = |a: &&At, b: &&At| a.value.total_cmp(&b.value).then(b.run.cmp(&a.run));
            let worst = if c.op.larger_is_worse() {
                vals.iter().max_by(pick)
            } else {
                vals.iter().min_by(pick)
            };
            CriterionYield {
                criterion: c.text.clone(),
                passed: ok,
                yield_: if n == 0 { 0.0 } else { ok as f64 / n as f64 },
                worst: worst.cloned(),
            }
        })
        .collect()
}

/// Appends `line` to the journal and flushes it to the disk's cache.
pub(crate) fn append(journal: &mut std::fs::File, line: &str) -> std::io::Result<()> {
    journal.write_all(line.as_bytes())?;
    journal.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(i: usize, tf: &str, pass: bool) -> Row {
        Row {
            i,
            params: vec![("k".into(), (i * 10).to_string())],
            cells: vec![("t_f".into(), tf.into()), ("mode".into(), "a,b".into())],
            pass,
            reason: if pass {
                String::new()
            } else {
                "t_f = 9 fails".into()
            },
            command: format!("jcservo cosim --k={}", i * 10),
        }
    }

    #[test]
    fn a_journal_cut_short_keeps_its_whole_lines_in_run_order() {
        let text = format!(
            "{}{}{}",
            journal_line(&row(2, "0.3", true)),
            journal_line(&row(0, "0.1", true)),
            &journal_line(&row(1, "0.2", true))[..20]
        );
        let rows = read_journal(&text);
        assert_eq!(rows.iter().map(|r| r.i).collect::<Vec<_>>(), [0, 2]);
        assert_eq!(rows[1], row(2, "0.3", true));
    }

    #[test]
    fn the_csv_quotes_what_needs_it_and_the_summary_finds_the_worst() {
        let spec =
            Spec::parse("[grid]\nk = { values = [0, 10, 20] }\n[criteria]\nt_f = \"< 0.25\"")
                .unwrap();
        let rows = vec![row(0, "0.1", true), row(1, "0.3", false), row(2, "", false)];
        let keys = keys(&rows);
        let csv = csv(&spec, &rows, &keys);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "run,k,t_f,mode,pass,reason,command");
        assert_eq!(lines[1], "0,0,0.1,\"a,b\",true,,jcservo cosim --k=0");
        assert_eq!(
            lines[3],
            "2,20,,\"a,b\",false,t_f = 9 fails,jcservo cosim --k=20"
        );
        let s = summary(&spec, &rows, &keys);
        assert_eq!((s.runs, s.passed, s.errors), (3, 1, 0));
        let c = &s.criteria[0];
        assert_eq!(c.passed, 1);
        assert_eq!(c.worst, Some(At { run: 1, value: 0.3 }));
        assert_eq!(s.extremes[0].min, At { run: 0, value: 0.1 });
    }
}
