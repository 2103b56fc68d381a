//! VCD traces of model runs, for GTKWave.
//!
//! [`Trace::create`] opens `target/vcd/<name>.vcd` (under the workspace
//! root) — written to `<name>.vcd.tmp` and renamed into place by
//! [`Trace::finish`] (or on drop), so a reader never sees a half-written file.
//! One timestamp per clock cycle, with a 1 ns timescale, so the time axis
//! reads as the cycle number (not as real time at 90 MHz). Only changed
//! values are written.
//!
//! ```text
//! let mut t = Trace::create("quad_glitches", &[("enc_a", 1), ("position", 32)])?;
//! t.sample(&[a as u64, pos as u64])?;   // once per cycle
//! t.finish()?;                           // rename into place
//! ```

use std::fs::{self, File};
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};

use vcd::{IdCode, TimescaleUnit, Value};

/// Directory that holds every trace: `<workspace>/target/vcd`.
pub fn trace_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("model crate lives inside the workspace")
        .join("target")
        .join("vcd")
}

/// A VCD file being written, one sample per clock cycle.
pub struct Trace {
    writer: Option<vcd::Writer<BufWriter<File>>>,
    ids: Vec<(IdCode, u32)>,
    last: Vec<Option<u64>>,
    cycle: u64,
    tmp: PathBuf,
    path: PathBuf,
}

impl Trace {
    /// Creates `target/vcd/<name>.vcd` with one wire per `(name, width)`,
    /// widths 1..=64, inside a module scope called `jcservo`.
    pub fn create(name: &str, signals: &[(&str, u32)]) -> io::Result<Trace> {
        Self::create_in(&trace_dir(), name, signals)
    }

    /// Like [`Trace::create`] but in an explicit directory.
    pub fn create_in(dir: &Path, name: &str, signals: &[(&str, u32)]) -> io::Result<Trace> {
        if name.is_empty() || name.contains(['/', '\\']) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("trace name must be a plain file stem, got {name:?}"),
            ));
        }
        for (sig, w) in signals {
            if !(1..=64).contains(w) {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("trace signal {sig:?}: width must be 1..=64, got {w}"),
                ));
            }
        }
        fs::create_dir_all(dir)?;
        let path = dir.join(format!("{name}.vcd"));
        let tmp = dir.join(format!("{name}.vcd.tmp"));
        let mut w = vcd::Writer::new(BufWriter::new(File::create(&tmp)?));
        w.timescale(1, TimescaleUnit::NS)?;
        w.add_module("jcservo")?;
        let mut ids = Vec::with_capacity(signals.len());
        for (sig, width) in signals {
            ids.push((w.add_wire(*width, sig)?, *width));
        }
        w.upscope()?;
        w.enddefinitions()?;
        Ok(Trace {
            writer: Some(w),
            last: vec![None; ids.len()],
            ids,
            cycle: 0,
            tmp,
            path,
        })
    }

    /// Path the finished trace will have.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Records one clock cycle; `values` in the order of the signal list,
    /// each masked to its width.
    pub fn sample(&mut self, values: &[u64]) -> io::Result<()> {
        if values.len() != self.ids.len() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "trace sample has {} values for {} signals",
                    values.len(),
                    self.ids.len()
                ),
            ));
        }
        let w = self.writer.as_mut().expect("trace already finished");
        let mut stamped = false;
        for (k, (&v, &(id, width))) in values.iter().zip(&self.ids).enumerate() {
            let v = if width == 64 {
                v
            } else {
                v & ((1u64 << width) - 1)
            };
            if self.last[k] == Some(v) {
                continue;
            }
            if !stamped {
                w.timestamp(self.cycle)?;
                stamped = true;
            }
            self.last[k] = Some(v);
            if width == 1 {
                w.change_scalar(id, v != 0)?;
            } else {
                w.change_vector(id, (0..width).rev().map(|b| Value::from((v >> b) & 1 == 1)))?;
            }
        }
        self.cycle += 1;
        Ok(())
    }

    /// Writes the final timestamp, flushes and renames the file into place.
    pub fn finish(mut self) -> io::Result<PathBuf> {
        self.close()?;
        Ok(self.path.clone())
    }

    fn close(&mut self) -> io::Result<()> {
        if let Some(mut w) = self.writer.take() {
            w.timestamp(self.cycle)?;
            w.flush()?;
            drop(w);
            fs::rename(&self.tmp, &self.path)?;
        }
        Ok(())
    }
}

impl Drop for Trace {
    fn drop(&mut self) {
        let _ = self.close();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trace written here reads back with the vcd parser: same wires,
    /// widths and the values we sampled.
    #[test]
    fn trace_reads_back_with_the_vcd_parser() {
        let dir = trace_dir();
        let mut t = Trace::create_in(&dir, "trace_selftest", &[("a", 1), ("n", 12)]).unwrap();
        for c in 0..10u64 {
            t.sample(&[c & 1, c * 300]).unwrap();
        }
        let path = t.finish().unwrap();
        let mut p = vcd::Parser::new(io::BufReader::new(File::open(&path).unwrap()));
        let header = p.parse_header().unwrap();
        let n = header.find_var(&["jcservo", "n"]).expect("wire n");
        assert_eq!(n.size, 12);
        let mut last_n = None;
        let mut stamps = 0;
        for cmd in p {
            match cmd.unwrap() {
                vcd::Command::Timestamp(_) => stamps += 1,
                vcd::Command::ChangeVector(id, v) if id == n.code => {
                    let val = v
                        .iter()
                        .fold(0u64, |acc, b| (acc << 1) | (b == Value::V1) as u64);
                    last_n = Some(val);
                }
                _ => {}
            }
        }
        assert_eq!(last_n, Some((9 * 300) & 0xfff));
        assert_eq!(stamps, 11);
    }

    #[test]
    fn bad_names_and_widths_are_rejected() {
        let e = Trace::create("a/b", &[("x", 1)]).err().unwrap();
        assert_eq!(
            e.to_string(),
            "trace name must be a plain file stem, got \"a/b\""
        );
        let e = Trace::create("w", &[("x", 65)]).err().unwrap();
        assert_eq!(
            e.to_string(),
            "trace signal \"x\": width must be 1..=64, got 65"
        );
    }
}
