//! `SPEC.toml` of `jcservo sweep`: the base run, the parameters to vary
//! (a grid, Monte Carlo draws, or both) and the pass criteria.
//!
//! ```text
//!  command = "cosim"            # or "step"
//!  [base]                       # any option of the command, by its long name
//!  controller = "jctoc"         #   string / number → --name=value, true → --name,
//!  duration = 1.5               #   an array → the option repeated (--fault)
//!  [grid]                       # the cartesian product (keys in name order)
//!  dob = { values = ["idob:100", "t1o2:650"] }
//!  k = { linspace = [512, 2048, 4] }       # lo, hi, n (n ≥ 2, or [x, x, 1])
//!  [monte_carlo]                # `draws` per grid point
//!  draws = 100
//!  seed = 7
//!  plant-b = { uniform = [144.4, 216.6] }
//!  irq-latency = { log_uniform = [1e-6, 2e-5] }
//!  phase-error = { normal = [0.1, 0.03] }  # mean, standard deviation
//!  [criteria]                   # summary key = "OP NUMBER [UNIT]", or a list of them
//!  max_ss_error = ["< 5 counts", "< 20 counts"]
//!  faults = "== 0"
//!  [keep]
//!  runs = [0, 17]               # these runs' whole output in DIR/runs/<i>/
//! ```
//!
//! # Rules
//! * Tables are read in the order of their keys' names. Run i is grid point
//!   ⌊i / draws⌋ (the last grid key varies fastest) with
//!   draw d = i mod draws; its random draws come from a generator seeded by
//!   (seed, d) alone, so a run's parameters depend only on the spec and i,
//!   and every grid point sees the same draws (common random numbers: the
//!   grid's values are compared under the same tolerances).
//! * Option names are the command's long options (`plant-b`, `irq-latency`;
//!   `_` is read as `-`). An unknown name, a parameter in both tables or in
//!   the base, an empty or impossible range (lo > hi, n = 0, log-uniform
//!   with lo ≤ 0, a negative deviation), an unknown table or key: an error
//!   naming the entry. The command itself checks every run's values.
//! * The criteria and their units: [`super::criteria`].

use std::collections::BTreeMap;

use serde::Deserialize;

use super::criteria::criterion;
pub(crate) use super::criteria::Criterion;

/// The command a sweep runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Command {
    /// `jcservo cosim` (the default).
    Cosim,
    /// `jcservo step`.
    Step,
}

impl Command {
    /// The subcommand's name.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Command::Cosim => "cosim",
            Command::Step => "step",
        }
    }
}

/// One option value in argv form.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Value {
    /// `--name=text`.
    Text(String),
    /// `--name` when true, nothing when false.
    Flag(bool),
    /// `--name=a --name=b …`.
    List(Vec<String>),
}

impl Value {
    /// The value as a CSV cell and in a command line.
    pub(crate) fn cell(&self) -> String {
        match self {
            Value::Text(t) => t.clone(),
            Value::Flag(b) => b.to_string(),
            Value::List(l) => l.join(" "),
        }
    }
}

/// A Monte Carlo distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Dist {
    /// Uniform on [lo, hi].
    Uniform(f64, f64),
    /// Normal (mean, standard deviation).
    Normal(f64, f64),
    /// exp of uniform on [ln lo, ln hi].
    LogUniform(f64, f64),
}

/// A parsed, checked sweep spec.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Spec {
    /// The command each run is.
    pub command: Command,
    /// The base options.
    pub base: Vec<(String, Value)>,
    /// The grid's parameters and their values, by name.
    pub grid: Vec<(String, Vec<Value>)>,
    /// Draws per grid point (1 without Monte Carlo).
    pub draws: usize,
    /// The Monte Carlo seed.
    pub seed: u64,
    /// The Monte Carlo parameters.
    pub random: Vec<(String, Dist)>,
    /// The pass criteria.
    pub criteria: Vec<Criterion>,
    /// Runs whose whole output is kept.
    pub keep: Vec<usize>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    command: Option<String>,
    #[serde(default)]
    base: toml::Table,
    #[serde(default)]
    grid: toml::Table,
    #[serde(default)]
    monte_carlo: toml::Table,
    #[serde(default)]
    criteria: toml::Table,
    keep: Option<Keep>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Keep {
    runs: Vec<usize>,
}

/// The error of an entry: `[table] key: why`.
pub(crate) fn bad(table: &str, key: &str, why: impl std::fmt::Display) -> String {
    format!("[{table}] {key}: {why}")
}

/// An option name as the command spells it.
pub(crate) fn option_name(key: &str) -> String {
    key.replace('_', "-")
}

impl Spec {
    /// Parses and checks `text` (what the TOML itself can tell: the
    /// options' names and values are checked by the command, see
    /// [`super::runs`]).
    pub(crate) fn parse(text: &str) -> Result<Spec, String> {
        let raw: Raw = toml::from_str(text).map_err(|e| e.to_string())?;
        let command = match raw.command.as_deref() {
            None | Some("cosim") => Command::Cosim,
            Some("step") => Command::Step,
            Some(c) => return Err(format!("command: `{c}` is not cosim or step")),
        };
        let base = raw
            .base
            .iter()
            .map(|(k, v)| Ok((option_name(k), value("base", k, v)?)))
            .collect::<Result<Vec<_>, String>>()?;
        let grid = raw
            .grid
            .iter()
            .map(|(k, v)| Ok((option_name(k), grid_values(k, v)?)))
            .collect::<Result<Vec<_>, String>>()?;
        let (draws, seed, random) = monte_carlo(&raw.monte_carlo)?;
        let mut criteria = Vec::new();
        for (k, v) in &raw.criteria {
            match v {
                toml::Value::Array(a) => {
                    for x in a {
                        criteria.push(criterion(k, x)?);
                    }
                }
                x => criteria.push(criterion(k, x)?),
            }
        }
        let spec = Spec {
            command,
            base,
            grid,
            draws,
            seed,
            random,
            criteria,
            keep: raw.keep.map(|k| k.runs).unwrap_or_default(),
        };
        spec.check_names()?;
        Ok(spec)
    }

    /// No option set twice; kept runs exist.
    fn check_names(&self) -> Result<(), String> {
        let mut seen: BTreeMap<&str, &str> = BTreeMap::new();
        let names = (self.base.iter().map(|(n, _)| (n, "base")))
            .chain(self.grid.iter().map(|(n, _)| (n, "grid")))
            .chain(self.random.iter().map(|(n, _)| (n, "monte_carlo")));
        for (n, table) in names {
            if n == "out" || n == "force" {
                return Err(bad(table, n, "the sweep sets --out itself"));
            }
            if let Some(first) = seen.insert(n, table) {
                return Err(bad(table, n, format!("already set in [{first}]")));
            }
        }
        if let Some(&k) = self.keep.iter().find(|&&k| k >= self.runs()) {
            return Err(bad(
                "keep",
                "runs",
                format!(
                    "run {k} does not exist (the sweep has {} runs)",
                    self.runs()
                ),
            ));
        }
        Ok(())
    }

    /// Number of runs: grid points × draws.
    pub(crate) fn runs(&self) -> usize {
        self.grid.iter().map(|(_, v)| v.len()).product::<usize>() * self.draws
    }

    /// The names of the swept parameters, grid first.
    pub(crate) fn swept(&self) -> Vec<String> {
        self.grid
            .iter()
            .map(|(n, _)| n.clone())
            .chain(self.random.iter().map(|(n, _)| n.clone()))
            .collect()
    }

    /// Run i's swept values, in [`Spec::swept`]'s order.
    pub(crate) fn params(&self, i: usize) -> Vec<(String, Value)> {
        let mut point = i / self.draws;
        let mut grid: Vec<(String, Value)> = Vec::new();
        for (name, vals) in self.grid.iter().rev() {
            grid.push((name.clone(), vals[point % vals.len()].clone()));
            point /= vals.len();
        }
        grid.reverse();
        // draw d is the same at every grid point (common random numbers)
        let mut rng = fastrand::Rng::with_seed(run_seed(self.seed, (i % self.draws) as u64));
        let random = self
            .random
            .iter()
            .map(|(name, d)| (name.clone(), Value::Text(draw(&mut rng, *d).to_string())));
        grid.into_iter().chain(random).collect()
    }
}

/// Run i's generator seed: SplitMix64 of the spec's seed and i.
pub(crate) fn run_seed(seed: u64, i: u64) -> u64 {
    let mut z = seed
        ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0x6A09_E667_F3BC_C909);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One draw of `d`.
fn draw(rng: &mut fastrand::Rng, d: Dist) -> f64 {
    match d {
        Dist::Uniform(lo, hi) => lo + (hi - lo) * rng.f64(),
        Dist::LogUniform(lo, hi) => (lo.ln() + (hi.ln() - lo.ln()) * rng.f64()).exp(),
        Dist::Normal(mean, sd) => {
            // Box–Muller; 1 - u in (0, 1] keeps the logarithm finite
            let (u1, u2) = (1.0 - rng.f64(), rng.f64());
            mean + sd * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        }
    }
}

/// A TOML value as an option value.
fn value(table: &str, key: &str, v: &toml::Value) -> Result<Value, String> {
    let text = |v: &toml::Value| -> Result<String, String> {
        match v {
            toml::Value::String(s) => Ok(s.clone()),
            toml::Value::Integer(n) => Ok(n.to_string()),
            toml::Value::Float(x) => Ok(x.to_string()),
            other => Err(bad(
                table,
                key,
                format!("{other} is not a string or a number"),
            )),
        }
    };
    match v {
        toml::Value::Boolean(b) => Ok(Value::Flag(*b)),
        toml::Value::Array(a) => Ok(Value::List(a.iter().map(text).collect::<Result<_, _>>()?)),
        other => Ok(Value::Text(text(other)?)),
    }
}

/// A number of a range table.
fn number(table: &str, key: &str, v: &toml::Value) -> Result<f64, String> {
    match v {
        toml::Value::Integer(n) => Ok(*n as f64),
        toml::Value::Float(x) if x.is_finite() => Ok(*x),
        other => Err(bad(table, key, format!("{other} is not a finite number"))),
    }
}

/// `{ values = [...] }` or `{ linspace = [lo, hi, n] }`.
fn grid_values(key: &str, v: &toml::Value) -> Result<Vec<Value>, String> {
    let t = v.as_table().filter(|t| t.len() == 1).ok_or_else(|| {
        bad(
            "grid",
            key,
            "expected { values = [...] } or { linspace = [lo, hi, n] }",
        )
    })?;
    let (kind, arg) = t.iter().next().expect("one entry");
    let arr = arg
        .as_array()
        .ok_or_else(|| bad("grid", key, format!("{kind} takes an array")))?;
    match kind.as_str() {
        "values" if arr.is_empty() => Err(bad("grid", key, "values is empty")),
        "values" => arr.iter().map(|x| value("grid", key, x)).collect(),
        "linspace" => {
            let n = match arr.get(2) {
                Some(toml::Value::Integer(n)) if arr.len() == 3 && *n >= 1 => *n as usize,
                _ => {
                    return Err(bad(
                        "grid",
                        key,
                        "linspace is [lo, hi, n] with a whole n >= 1",
                    ))
                }
            };
            let (lo, hi) = (number("grid", key, &arr[0])?, number("grid", key, &arr[1])?);
            if n == 1 && lo != hi {
                return Err(bad("grid", key, "linspace with n = 1 needs lo = hi"));
            }
            if lo > hi {
                return Err(bad("grid", key, format!("linspace lo {lo} > hi {hi}")));
            }
            let step = if n > 1 {
                (hi - lo) / (n - 1) as f64
            } else {
                0.0
            };
            Ok((0..n)
                .map(|j| {
                    let x = if j + 1 == n { hi } else { lo + step * j as f64 };
                    Value::Text(x.to_string())
                })
                .collect())
        }
        other => Err(bad(
            "grid",
            key,
            format!("unknown range `{other}` (values, linspace)"),
        )),
    }
}

/// `[monte_carlo]`'s draws, seed and distributions.
type MonteCarlo = (usize, u64, Vec<(String, Dist)>);

/// `[monte_carlo]`: draws, seed and the distributions.
fn monte_carlo(t: &toml::Table) -> Result<MonteCarlo, String> {
    let mut draws = None;
    let mut seed = 0;
    let mut dists = Vec::new();
    for (k, v) in t {
        match (k.as_str(), v) {
            ("draws", toml::Value::Integer(n)) if *n >= 1 => draws = Some(*n as usize),
            ("draws", _) => return Err(bad("monte_carlo", k, "a whole number >= 1")),
            ("seed", toml::Value::Integer(n)) if *n >= 0 => seed = *n as u64,
            ("seed", _) => return Err(bad("monte_carlo", k, "a whole number >= 0")),
            _ => dists.push((option_name(k), dist(k, v)?)),
        }
    }
    match (draws, dists.is_empty()) {
        (None, false) => Err(bad(
            "monte_carlo",
            "draws",
            "missing (how many draws per grid point)",
        )),
        (Some(_), true) => Err(bad("monte_carlo", "draws", "no parameter to draw")),
        (d, _) => Ok((d.unwrap_or(1), seed, dists)),
    }
}

/// `{ uniform = [lo, hi] }`, `{ normal = [mean, sd] }`, `{ log_uniform = [lo, hi] }`.
fn dist(key: &str, v: &toml::Value) -> Result<Dist, String> {
    let form =
        "expected { uniform = [lo, hi] }, { normal = [mean, sd] } or { log_uniform = [lo, hi] }";
    let t = v
        .as_table()
        .filter(|t| t.len() == 1)
        .ok_or_else(|| bad("monte_carlo", key, form))?;
    let (kind, arg) = t.iter().next().expect("one entry");
    let arr = arg
        .as_array()
        .filter(|a| a.len() == 2)
        .ok_or_else(|| bad("monte_carlo", key, format!("{kind} takes two numbers")))?;
    let (a, b) = (
        number("monte_carlo", key, &arr[0])?,
        number("monte_carlo", key, &arr[1])?,
    );
    match kind.as_str() {
        "uniform" if a > b => Err(bad("monte_carlo", key, format!("uniform lo {a} > hi {b}"))),
        "uniform" => Ok(Dist::Uniform(a, b)),
        "log_uniform" if !(a > 0.0 && a <= b) => Err(bad(
            "monte_carlo",
            key,
            format!("log_uniform needs 0 < lo <= hi, got [{a}, {b}]"),
        )),
        "log_uniform" => Ok(Dist::LogUniform(a, b)),
        "normal" if b < 0.0 => Err(bad("monte_carlo", key, format!("normal sd {b} < 0"))),
        "normal" => Ok(Dist::Normal(a, b)),
        other => Err(bad(
            "monte_carlo",
            key,
            format!("unknown distribution `{other}`; {form}"),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::criteria::{Op, RAD_PER_COUNT};

    const SPEC: &str = r#"
        [base]
        duration = 0.05
        [grid]
        dob = { values = ["idob:100", "t1o2:650"] }
        k = { linspace = [512, 2048, 3] }
        [monte_carlo]
        draws = 4
        seed = 3
        plant_b = { uniform = [144.4, 216.6] }
        irq-latency = { log_uniform = [1e-6, 2e-5] }
        [criteria]
        max_ss_error = ["< 5 counts", "< 20 counts"]
        faults = "== 0"
    "#;

    #[test]
    fn runs_are_the_grid_times_the_draws_and_depend_on_i_alone() {
        let s = Spec::parse(SPEC).unwrap();
        assert_eq!(s.runs(), 2 * 3 * 4);
        assert_eq!(s.swept(), ["dob", "k", "irq-latency", "plant-b"]);
        // the last grid key varies fastest, draws fastest of all
        let p = s.params(4);
        assert_eq!(p[0].1, Value::Text("idob:100".into()));
        assert_eq!(p[1].1, Value::Text("1280".into()));
        assert_eq!(s.params(12)[0].1, Value::Text("t1o2:650".into()));
        assert_eq!(s.params(23)[1].1, Value::Text("2048".into()));
        // the same i, the same draw; another i, another
        assert_eq!(s.params(5), Spec::parse(SPEC).unwrap().params(5));
        assert_ne!(s.params(5)[2], s.params(6)[2]);
        // draw d is the same at every grid point
        assert_eq!(s.params(1)[2..], s.params(1 + 4 * 5)[2..]);
        for i in 0..s.runs() {
            let b: f64 = s.params(i)[3].1.cell().parse().unwrap();
            assert!((144.4..=216.6).contains(&b), "{b}");
            let l: f64 = s.params(i)[2].1.cell().parse().unwrap();
            assert!((1e-6..=2e-5).contains(&l), "{l}");
        }
        // tables by name: faults first, then both bounds on max_ss_error
        let c = &s.criteria[1];
        assert_eq!((c.key.as_str(), c.op), ("max_ss_error", Op::Lt));
        assert!((c.bound - 5.0 * RAD_PER_COUNT).abs() < 1e-18);
        assert_eq!(s.criteria[2].text, "max_ss_error < 20 counts");
    }

    #[test]
    fn a_normal_draw_has_its_mean_and_deviation() {
        let mut rng = fastrand::Rng::with_seed(1);
        let x: Vec<f64> = (0..20000)
            .map(|_| draw(&mut rng, Dist::Normal(2.0, 0.5)))
            .collect();
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let sd = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
        assert!(
            (m - 2.0).abs() < 0.02 && (sd - 0.5).abs() < 0.02,
            "{m} {sd}"
        );
    }

    #[test]
    fn bad_entries_are_named() {
        let cases = [
            (
                "[grid]\nk = { linspace = [2, 1, 3] }",
                "[grid] k: linspace lo 2 > hi 1",
            ),
            (
                "[grid]\nk = { linspace = [1, 2, 0] }",
                "[grid] k: linspace is [lo, hi, n]",
            ),
            ("[grid]\nk = { values = [] }", "[grid] k: values is empty"),
            (
                "[grid]\nk = { steps = [1] }",
                "[grid] k: unknown range `steps`",
            ),
            (
                "[monte_carlo]\ndraws = 2\nk = { uniform = [3, 1] }",
                "[monte_carlo] k: uniform lo 3 > hi 1",
            ),
            (
                "[monte_carlo]\ndraws = 2\nk = { log_uniform = [0, 1] }",
                "[monte_carlo] k: log_uniform needs 0 < lo",
            ),
            (
                "[monte_carlo]\ndraws = 2\nk = { normal = [0, -1] }",
                "[monte_carlo] k: normal sd -1 < 0",
            ),
            (
                "[monte_carlo]\nk = { uniform = [0, 1] }",
                "[monte_carlo] draws: missing",
            ),
            (
                "[monte_carlo]\ndraws = 0\nk = { uniform = [0, 1] }",
                "[monte_carlo] draws: a whole number",
            ),
            (
                "[criteria]\nx = \"about 3\"",
                "[criteria] x: expected \"OP NUMBER [UNIT]\"",
            ),
            (
                "[criteria]\nx = \"< 3 furlongs\"",
                "[criteria] x: unknown unit `furlongs`",
            ),
            (
                "[base]\nk = 1\n[grid]\nk = { values = [2] }",
                "[grid] k: already set in [base]",
            ),
            (
                "[base]\nout = \"x\"",
                "[base] out: the sweep sets --out itself",
            ),
            (
                "[keep]\nruns = [1]",
                "[keep] runs: run 1 does not exist (the sweep has 1 runs)",
            ),
            ("command = \"gen\"", "command: `gen` is not cosim or step"),
            ("[bases]\nk = 1", "unknown field `bases`"),
        ];
        for (text, want) in cases {
            let e = Spec::parse(text).unwrap_err();
            assert!(e.contains(want), "{text}: `{e}` lacks `{want}`");
        }
    }
}
