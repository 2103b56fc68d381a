//! Reading traces back with the `vcd` crate's parser (the ground truth for
//! what the writer produced).

#![allow(dead_code)]

use std::collections::HashMap;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use vcd::{Command, Header, IdCode, ReferenceIndex, ScopeItem, Value};

/// A parsed value change.
#[derive(Clone, Debug, PartialEq)]
pub enum Change {
    Bits(u64),
    Real(f64),
}

/// A VCD file as the parser sees it.
pub struct Parsed {
    pub header: Header,
    /// Every timestamp in file order.
    pub stamps: Vec<u64>,
    /// Per id code: (time, value) in file order.
    pub changes: HashMap<IdCode, Vec<(u64, Change)>>,
}

fn bits(v: impl Iterator<Item = Value>) -> u64 {
    v.fold(0, |acc, b| (acc << 1) | u64::from(b == Value::V1))
}

/// Parses the whole file at `path`.
pub fn parse(path: &Path) -> Parsed {
    let mut p = vcd::Parser::new(BufReader::new(File::open(path).unwrap()));
    let header = p.parse_header().unwrap();
    let (mut stamps, mut changes) = (Vec::new(), HashMap::<IdCode, Vec<_>>::new());
    let mut now = 0;
    for cmd in p {
        match cmd.unwrap() {
            Command::Timestamp(t) => {
                now = t;
                stamps.push(t);
            }
            Command::ChangeScalar(id, v) => {
                changes
                    .entry(id)
                    .or_default()
                    .push((now, Change::Bits(u64::from(v == Value::V1))));
            }
            Command::ChangeVector(id, v) => {
                changes
                    .entry(id)
                    .or_default()
                    .push((now, Change::Bits(bits(v.iter()))));
            }
            Command::ChangeReal(id, v) => {
                changes.entry(id).or_default().push((now, Change::Real(v)));
            }
            _ => {}
        }
    }
    Parsed {
        header,
        stamps,
        changes,
    }
}

impl Parsed {
    /// The id code of the variable at `path` (scopes then reference).
    pub fn code(&self, path: &[&str]) -> IdCode {
        self.header
            .find_var(path)
            .unwrap_or_else(|| panic!("no variable {path:?}"))
            .code
    }

    /// The value of `id` in effect at time `t` (last change at or before `t`).
    pub fn value_at(&self, id: IdCode, t: u64) -> Option<Change> {
        self.changes
            .get(&id)?
            .iter()
            .take_while(|(at, _)| *at <= t)
            .last()
            .map(|(_, v)| v.clone())
    }

    /// GTKWave's full name of every variable: scopes joined by `.`, then
    /// the reference and its index as declared (`[31:0]`).
    pub fn full_names(&self) -> Vec<String> {
        fn walk(items: &[ScopeItem], prefix: &str, out: &mut Vec<String>) {
            for i in items {
                match i {
                    ScopeItem::Scope(s) => {
                        walk(&s.items, &format!("{prefix}{}.", s.identifier), out)
                    }
                    ScopeItem::Var(v) => out.push(match v.index {
                        Some(ReferenceIndex::Range(m, l)) => {
                            format!("{prefix}{}[{m}:{l}]", v.reference)
                        }
                        Some(ReferenceIndex::BitSelect(b)) => {
                            format!("{prefix}{}[{b}]", v.reference)
                        }
                        None => format!("{prefix}{}", v.reference),
                    }),
                    _ => {}
                }
            }
        }
        let mut out = Vec::new();
        walk(&self.header.items, "", &mut out);
        out
    }
}

/// round(n · 10¹² / 90 MHz) = round(n · 100 000 / 9) ps: the rising edge of
/// cycle n at 90 MHz (9 is odd, so there are no ties).
pub fn rise_90mhz(n: u64) -> u64 {
    ((u128::from(n) * 100_000 + 4) / 9) as u64
}

/// round((n + ½) · 10¹² / 90 MHz) = round((2n + 1) · 50 000 / 9) ps.
pub fn fall_90mhz(n: u64) -> u64 {
    (((2 * u128::from(n) + 1) * 50_000 + 4) / 9) as u64
}
