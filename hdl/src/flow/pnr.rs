//! nextpnr-ice40 over several placement seeds: the Fmax spread of one
//! synthesised netlist.
//!
//! ```text
//!                       ┌─ nextpnr-ice40 --seed 1 ─► Fmax₁, critical path₁ ─┐
//!   ice40.json (yosys) ─┼─ nextpnr-ice40 --seed 2 ─► Fmax₂, critical path₂ ─┼─► min / median / max
//!                       └─ …            --seed N ─► Fmax_N               ─┘
//!                          (at most [`PNR_JOBS`] runs at a time)
//! ```
//!
//! Rules:
//! - the seeds are `1..=N`, `1 ≤ N ≤ MAX_SEEDS` ([`check_seeds`]);
//! - every seed places and routes the same netlist with the same options
//!   (`--hx8k --package ct256 --freq 90 --timing-allow-fail`), each in its
//!   own log `nextpnr-seed<k>.log`;
//! - the median of an even count is the mean of the two middle values;
//! - the design's Fmax ([`super::SynthReport::fmax_mhz`]) is the minimum: the
//!   worst seed is what a board build can count on.
//!
//! This module is also the one reader of the place-and-route tools' text
//! (used by [`super::synth`] and [`super::bitstream`]):
//!
//! | parser | reads | rule |
//! |---|---|---|
//! | [`parse_fmax`] | nextpnr `Max frequency for clock 'c': f MHz` | the last figure of each clock (nextpnr reports after placement and again after routing), smallest over clocks |
//! | [`parse_critical_path`] | nextpnr `Critical path report for clock` | the last report: first source cell, setup cell, delay summary |
//! | [`parse_lcs`] | nextpnr `ICESTORM_LC: used/ total` | the first such line |
//! | [`parse_utilisation`] | nextpnr `Device utilisation:` block | the last block, one `cell: used/ total` line each |
//! | [`parse_icetime`] | icetime `Total path delay: x ns (f MHz)` or `Timing estimate: …` | the last line of the first key found |

use super::{run_tool, FlowError};
use std::path::Path;

/// Largest accepted seed count.
pub const MAX_SEEDS: u32 = 32;

/// nextpnr runs at a time (the flow's machines have two cores).
pub const PNR_JOBS: usize = 2;

/// Target frequency handed to nextpnr, MHz (the requirement, SPEC §1).
pub const PNR_TARGET_MHZ: f64 = 90.0;

/// The outcome of one nextpnr seed.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedRun {
    /// The `--seed` value.
    pub seed: u32,
    /// Fmax after routing, MHz (smallest over clocks).
    pub fmax_mhz: f64,
    /// Routed critical path: start cell, end cell, "x ns logic, y ns routing".
    pub critical_path: Option<(String, String, String)>,
    /// Logic cells used and the device's total.
    pub lcs: Option<(u64, u64)>,
}

/// Checks a seed count: `1 ≤ seeds ≤ MAX_SEEDS`.
pub fn check_seeds(seeds: u32) -> Result<(), FlowError> {
    if (1..=MAX_SEEDS).contains(&seeds) {
        Ok(())
    } else {
        Err(FlowError::BadArg {
            param: "seeds".into(),
            msg: format!("must be between 1 and {MAX_SEEDS} (got {seeds})"),
        })
    }
}

/// Minimum, median and maximum of `v` (`None` when empty).
pub fn min_median_max(v: &[f64]) -> Option<(f64, f64, f64)> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    let med = if n % 2 == 1 {
        s[n / 2]
    } else {
        (s[n / 2 - 1] + s[n / 2]) / 2.0
    };
    Some((s[0], med, s[n - 1]))
}

// ───────────────────────────── log parsers ─────────────────────────────

/// nextpnr's Fmax: the last `Max frequency for clock` figure of each clock
/// (the post-route one), smallest over clocks; `None` without such a line.
pub fn parse_fmax(log: &str) -> Option<f64> {
    // "Info: Max frequency for clock 'clk': 96.12 MHz (PASS at 90.00 MHz)"
    let mut last: Vec<(&str, f64)> = vec![];
    for l in log.lines() {
        let Some(r) = l.split("Max frequency for clock").nth(1) else {
            continue;
        };
        let mut parts = r.rsplitn(2, "':");
        let (Some(fig), Some(name)) = (parts.next(), parts.next()) else {
            continue;
        };
        let Some(f) = fig.split_whitespace().next().and_then(|x| x.parse().ok()) else {
            continue;
        };
        let name = name.trim().trim_start_matches('\'');
        last.retain(|(n, _)| *n != name);
        last.push((name, f));
    }
    last.into_iter().map(|(_, f)| f).reduce(f64::min)
}

/// The last "Critical path report for clock" of a nextpnr log: first
/// source cell, setup cell, delay summary. Cell names are cut at the first
/// `_SB_` (the part Yosys appends to the HDL net name).
pub fn parse_critical_path(log: &str) -> Option<(String, String, String)> {
    let start = log.rfind("Critical path report for clock")?;
    let block = &log[start..];
    let block = &block[..block
        .find("Critical path report for cross-domain")
        .unwrap_or(block.len())];
    let cut = |n: &str| n.split("_SB_").next().unwrap_or(n).to_string();
    let from = block.lines().find_map(|l| {
        l.split(" Source ")
            .nth(1)
            .map(|r| cut(r.split_whitespace().next().unwrap_or("")))
    })?;
    let to = block
        .lines()
        .rev()
        .find_map(|l| l.split(" Setup ").nth(1))
        .map(|r| cut(r.split_whitespace().next().unwrap_or("")))?;
    let delay = block
        .lines()
        .rev()
        .find(|l| l.contains("ns logic,"))?
        .trim_start_matches("Info: ")
        .trim()
        .to_string();
    Some((from, to, delay))
}

/// The last "Device utilisation:" block of a nextpnr log, one
/// `cell: used/ total` line each (empty when there is none).
pub fn parse_utilisation(log: &str) -> String {
    let mut s = String::new();
    let mut on = false;
    for l in log.lines() {
        if l.contains("Device utilisation:") {
            s.clear();
            on = true;
            continue;
        }
        if on {
            let t = l.trim_start_matches("Info:").trim();
            if t.is_empty() || !t.contains(':') {
                on = false;
                continue;
            }
            s.push_str(t);
            s.push('\n');
        }
    }
    s
}

/// icetime's "Total path delay: 9.87 ns (101.32 MHz)" (report) or
/// "Timing estimate: 9.87 ns (101.32 MHz)" (console): (ns, MHz).
pub fn parse_icetime(out: &str) -> Option<(f64, f64)> {
    let key = ["Total path delay:", "Timing estimate:"]
        .into_iter()
        .find(|k| out.contains(k))?;
    let l = out.lines().rev().find(|l| l.contains(key))?;
    let rest = l.split(key).nth(1)?.trim();
    let ns: f64 = rest.split_whitespace().next()?.parse().ok()?;
    let mhz: f64 = rest
        .split('(')
        .nth(1)?
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    Some((ns, mhz))
}

/// "ICESTORM_LC: used / total" from a nextpnr log.
pub fn parse_lcs(log: &str) -> Option<(u64, u64)> {
    log.lines().find_map(|l| {
        let t = l.split("ICESTORM_LC:").nth(1)?;
        let mut it = t.split('/');
        let used = it.next()?.trim().parse().ok()?;
        let total = it.next()?.split_whitespace().next()?.parse().ok()?;
        Some((used, total))
    })
}

fn run_seed(dir: &Path, seed: u32) -> Result<SeedRun, FlowError> {
    let args: Vec<String> = [
        "--hx8k",
        "--package",
        "ct256",
        "--freq",
        &format!("{PNR_TARGET_MHZ}"),
        "--json",
        "ice40.json",
        "--asc",
        &format!("ice40-seed{seed}.asc"),
        "--seed",
        &seed.to_string(),
        // a missed frequency is a reported figure, not a tool failure;
        // failing to place or route still is
        "--timing-allow-fail",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let pnr = run_tool(
        dir,
        &format!("nextpnr-seed{seed}.log"),
        "nextpnr-ice40",
        &args,
    )?
    .check()?;
    let fmax_mhz = parse_fmax(&pnr.output).ok_or_else(|| FlowError::Parse {
        what: "Fmax (\"Max frequency for clock\")".into(),
        log: pnr.log.clone(),
    })?;
    Ok(SeedRun {
        seed,
        fmax_mhz,
        critical_path: parse_critical_path(&pnr.output),
        lcs: parse_lcs(&pnr.output),
    })
}

/// Places and routes `dir/ice40.json` with seeds `1..=seeds`, at most
/// [`PNR_JOBS`] at a time; the runs in seed order.
pub fn run_seeds(dir: &Path, seeds: u32) -> Result<Vec<SeedRun>, FlowError> {
    check_seeds(seeds)?;
    let all: Vec<u32> = (1..=seeds).collect();
    let mut out = Vec::with_capacity(all.len());
    for batch in all.chunks(PNR_JOBS) {
        let results: Vec<Result<SeedRun, FlowError>> = std::thread::scope(|s| {
            let hs: Vec<_> = batch
                .iter()
                .map(|&k| s.spawn(move || run_seed(dir, k)))
                .collect();
            hs.into_iter()
                .map(|h| h.join().expect("nextpnr runner thread panicked"))
                .collect()
        });
        for r in results {
            out.push(r?);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icetime_line_parses() {
        let out = "// Timing estimate: 10.41 ns (96.07 MHz)\nTotal number of logic levels: 9\nTotal path delay: 10.41 ns (96.07 MHz)\n";
        assert_eq!(parse_icetime(out), Some((10.41, 96.07)));
        assert_eq!(parse_icetime("nothing"), None);
        assert_eq!(
            parse_icetime("// Timing estimate: 10.05 ns (99.48 MHz)\n"),
            Some((10.05, 99.48))
        );
    }

    #[test]
    fn fmax_is_the_last_figure_of_each_clock_smallest_over_clocks() {
        let out = "Info: Max frequency for clock 'clk': 87.33 MHz (FAIL at 90.00 MHz)\n\
                   Info: Max frequency for clock 'clk': 96.12 MHz (PASS at 90.00 MHz)\n\
                   Info: Max frequency for clock 'clk_osc': 400.00 MHz (PASS at 12.00 MHz)\n";
        // The post-route figure of `clk` (the later one), smallest over clocks.
        assert_eq!(parse_fmax(out), Some(96.12));
        // Post-route lines need not be adjacent: the slow clock printed
        // first still counts.
        let gap = "Info: Max frequency for clock 'a': 150.00 MHz (PASS at 90.00 MHz)\n\
                   Info: Max frequency for clock 'b': 150.00 MHz (PASS at 90.00 MHz)\n\
                   Info: Routing..\n\
                   Info: Max frequency for clock 'a': 91.00 MHz (PASS at 90.00 MHz)\n\
                   Info:\n\
                   Info: Max frequency for clock 'b': 99.00 MHz (PASS at 90.00 MHz)\n";
        assert_eq!(parse_fmax(gap), Some(91.0));
        assert_eq!(parse_fmax("no timing here"), None);
    }

    #[test]
    fn utilisation_keeps_the_last_block() {
        let log = "Info: Device utilisation:\nInfo: \t ICESTORM_LC: 10/ 7680 0%\nInfo:\n\
                   Info: Device utilisation:\nInfo: \t ICESTORM_LC: 12/ 7680 0%\n\
                   Info: \t ICESTORM_RAM: 0/ 32 0%\nInfo:\nInfo: Placed 12 cells\n";
        assert_eq!(
            parse_utilisation(log),
            "ICESTORM_LC: 12/ 7680 0%\nICESTORM_RAM: 0/ 32 0%\n"
        );
    }
}
