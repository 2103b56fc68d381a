//! Per-cycle input/output vectors and their hex text format.
//!
//! A vector file has one line per clock cycle and one field per port:
//!
//! ```text
//!   <in_0> <in_1> … <in_k> <out_0> … <out_m>\n
//!   each field = exactly ceil(width/4) lower-case hex digits, zero-padded
//!   e.g. ports rst(1) en(1) d(8) | q(8) co(1):   "1 0 3f 00 0\n"
//! ```
//!
//! - Inputs come first, then outputs, each in port-list order; the clock is
//!   not a column (the test bench generates it).
//! - Line `n` (0-based) is cycle `n`: the inputs applied during the cycle and
//!   the outputs expected during it, *before* its rising edge — exactly the
//!   model's `step()` convention.
//! - No header and no comments: Verilog `$fscanf(fd, "%h …")`, VHDL-2008
//!   `hread` and the Verilator C++ main read it directly.
//! - Port widths are 1..=32 bits (split a wider port into several columns).
//!
//! [`VectorWriter`] streams rows to a file (constant memory, for millions of
//! cycles); [`Vectors`] keeps rows in memory, bit-packed (`ceil(total_bits/64)`
//! `u64` words per row), for small tests.

use super::{io_err, FlowError};
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

// ───────────────────────────── ports ─────────────────────────────

/// A named port of 1..=32 bits.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Port {
    /// Port name (identical in Verilog, VHDL and the vector columns).
    pub name: String,
    /// Width in bits, 1..=32.
    pub width: u32,
}

impl Port {
    /// A port; errors name the port and the allowed width range.
    pub fn new(name: &str, width: u32) -> Result<Port, FlowError> {
        super::check_ident("port name", name)?;
        if !(1..=32).contains(&width) {
            return Err(FlowError::BadPort {
                port: name.to_string(),
                msg: format!(
                    "width {width} out of range 1..=32 (split wider ports into several columns)"
                ),
            });
        }
        Ok(Port {
            name: name.to_string(),
            width,
        })
    }

    /// Number of hex digits of this port's column.
    pub fn digits(&self) -> usize {
        self.width.div_ceil(4) as usize
    }

    /// Largest value the port can carry.
    pub fn max(&self) -> u32 {
        if self.width == 32 {
            u32::MAX
        } else {
            (1u32 << self.width) - 1
        }
    }
}

/// Builds a port list from `(name, width)` pairs.
pub fn ports(list: &[(&str, u32)]) -> Result<Vec<Port>, FlowError> {
    list.iter().map(|&(n, w)| Port::new(n, w)).collect()
}

fn check_row(ports: &[Port], vals: &[u32], what: &str) -> Result<(), FlowError> {
    if ports.len() != vals.len() {
        return Err(FlowError::BadVectors(format!(
            "{what}: {} values for {} ports",
            vals.len(),
            ports.len()
        )));
    }
    for (p, &v) in ports.iter().zip(vals) {
        if v > p.max() {
            return Err(FlowError::BadPort {
                port: p.name.clone(),
                msg: format!(
                    "value {v:#x} does not fit in {} bits (max {:#x})",
                    p.width,
                    p.max()
                ),
            });
        }
    }
    Ok(())
}

const HEX: &[u8; 16] = b"0123456789abcdef";

fn push_hex(buf: &mut Vec<u8>, v: u32, digits: usize) {
    for i in (0..digits).rev() {
        buf.push(HEX[((v >> (4 * i)) & 0xf) as usize]);
    }
}

fn format_row(buf: &mut Vec<u8>, inputs: &[Port], ins: &[u32], outputs: &[Port], outs: &[u32]) {
    buf.clear();
    let mut first = true;
    for (p, &v) in inputs.iter().zip(ins).chain(outputs.iter().zip(outs)) {
        if !first {
            buf.push(b' ');
        }
        first = false;
        push_hex(buf, v, p.digits());
    }
    buf.push(b'\n');
}

// ───────────────────────────── streaming writer ─────────────────────────────

/// A written vector file: its path, ports and number of cycles.
#[derive(Clone, Debug)]
pub struct VectorFile {
    /// Absolute path of the hex file.
    pub path: PathBuf,
    /// Input columns.
    pub inputs: Vec<Port>,
    /// Output columns.
    pub outputs: Vec<Port>,
    /// Number of lines (cycles).
    pub cycles: u64,
}

/// Streams vector rows to a file in the [module format](self).
pub struct VectorWriter {
    out: BufWriter<File>,
    path: PathBuf,
    inputs: Vec<Port>,
    outputs: Vec<Port>,
    buf: Vec<u8>,
    cycles: u64,
}

impl VectorWriter {
    /// Creates (truncates) `path`.
    pub fn create(
        path: &Path,
        inputs: &[Port],
        outputs: &[Port],
    ) -> Result<VectorWriter, FlowError> {
        if outputs.is_empty() {
            return Err(FlowError::BadVectors(
                "at least one output port is required".into(),
            ));
        }
        let f = File::create(path).map_err(io_err(path))?;
        Ok(VectorWriter {
            out: BufWriter::with_capacity(1 << 20, f),
            path: path.to_path_buf(),
            inputs: inputs.to_vec(),
            outputs: outputs.to_vec(),
            buf: Vec::with_capacity(256),
            cycles: 0,
        })
    }

    /// Appends one cycle. Every value must fit its port.
    pub fn push(&mut self, ins: &[u32], outs: &[u32]) -> Result<(), FlowError> {
        check_row(&self.inputs, ins, "inputs")?;
        check_row(&self.outputs, outs, "outputs")?;
        format_row(&mut self.buf, &self.inputs, ins, &self.outputs, outs);
        self.out.write_all(&self.buf).map_err(io_err(&self.path))?;
        self.cycles += 1;
        Ok(())
    }

    /// Cycles written so far.
    pub fn cycles(&self) -> u64 {
        self.cycles
    }

    /// Flushes and closes the file.
    pub fn finish(mut self) -> Result<VectorFile, FlowError> {
        self.out.flush().map_err(io_err(&self.path))?;
        let path = self.path.canonicalize().map_err(io_err(&self.path))?;
        Ok(VectorFile {
            path,
            inputs: self.inputs,
            outputs: self.outputs,
            cycles: self.cycles,
        })
    }
}

impl VectorFile {
    /// Reads the file back row by row, calling `f(cycle, inputs, outputs)`.
    pub fn for_each_row(&self, mut f: impl FnMut(u64, &[u32], &[u32])) -> Result<(), FlowError> {
        let file = File::open(&self.path).map_err(io_err(&self.path))?;
        let rd = BufReader::with_capacity(1 << 20, file);
        let n_in = self.inputs.len();
        let mut vals = vec![0u32; n_in + self.outputs.len()];
        for (cycle, line) in rd.lines().enumerate() {
            let line = line.map_err(io_err(&self.path))?;
            let mut k = 0;
            for tok in line.split_ascii_whitespace() {
                if k >= vals.len() {
                    k += 1;
                    break;
                }
                vals[k] = u32::from_str_radix(tok, 16).map_err(|_| {
                    FlowError::BadVectors(format!(
                        "{}: line {}: bad hex field `{tok}`",
                        self.path.display(),
                        cycle + 1
                    ))
                })?;
                k += 1;
            }
            if k != vals.len() {
                return Err(FlowError::BadVectors(format!(
                    "{}: line {}: expected {} fields",
                    self.path.display(),
                    cycle + 1,
                    vals.len()
                )));
            }
            f(cycle as u64, &vals[..n_in], &vals[n_in..]);
        }
        Ok(())
    }
}

// ───────────────────────────── in-memory vectors ─────────────────────────────

/// In-memory, bit-packed vectors (for small tests; use [`VectorWriter`] for
/// millions of cycles).
#[derive(Clone, Debug)]
pub struct Vectors {
    /// Input columns.
    pub inputs: Vec<Port>,
    /// Output columns.
    pub outputs: Vec<Port>,
    /// Bit offset of each column (inputs then outputs) within a row.
    offsets: Vec<u32>,
    /// `u64` words per row.
    words: usize,
    /// Packed rows.
    rows: Vec<u64>,
}

impl Vectors {
    /// Empty vectors for the given ports.
    pub fn new(inputs: &[Port], outputs: &[Port]) -> Result<Vectors, FlowError> {
        if outputs.is_empty() {
            return Err(FlowError::BadVectors(
                "at least one output port is required".into(),
            ));
        }
        let mut offsets = Vec::new();
        let mut bit = 0u32;
        for p in inputs.iter().chain(outputs) {
            offsets.push(bit);
            bit += p.width;
        }
        Ok(Vectors {
            inputs: inputs.to_vec(),
            outputs: outputs.to_vec(),
            offsets,
            words: (bit as usize).div_ceil(64).max(1),
            rows: Vec::new(),
        })
    }

    /// Number of cycles.
    pub fn len(&self) -> usize {
        self.rows.len() / self.words
    }

    /// True if no cycle has been recorded.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    fn ports(&self) -> impl Iterator<Item = &Port> {
        self.inputs.iter().chain(&self.outputs)
    }

    /// Appends one cycle.
    pub fn push(&mut self, ins: &[u32], outs: &[u32]) -> Result<(), FlowError> {
        check_row(&self.inputs, ins, "inputs")?;
        check_row(&self.outputs, outs, "outputs")?;
        let base = self.rows.len();
        self.rows.resize(base + self.words, 0);
        let widths: Vec<u32> = self.ports().map(|p| p.width).collect();
        for (k, &v) in ins.iter().chain(outs).enumerate() {
            let off = self.offsets[k] as usize;
            let (w, b) = (off / 64, off % 64);
            self.rows[base + w] |= (v as u64) << b;
            if b + widths[k] as usize > 64 {
                self.rows[base + w + 1] |= (v as u64) >> (64 - b);
            }
        }
        Ok(())
    }

    /// The value of column `k` (inputs then outputs) in cycle `cycle`.
    fn get(&self, cycle: usize, k: usize, width: u32) -> u32 {
        let base = cycle * self.words;
        let off = self.offsets[k] as usize;
        let (w, b) = (off / 64, off % 64);
        let mut v = self.rows[base + w] >> b;
        if b + width as usize > 64 {
            v |= self.rows[base + w + 1] << (64 - b);
        }
        (v & ((1u64 << width) - 1)) as u32
    }

    /// Inputs and outputs of cycle `cycle` (`None` past the end).
    pub fn row(&self, cycle: usize) -> Option<(Vec<u32>, Vec<u32>)> {
        if cycle >= self.len() {
            return None;
        }
        let n_in = self.inputs.len();
        let all: Vec<u32> = self
            .ports()
            .enumerate()
            .map(|(k, p)| self.get(cycle, k, p.width))
            .collect();
        Some((all[..n_in].to_vec(), all[n_in..].to_vec()))
    }

    /// Overwrites output `port` of cycle `cycle` (e.g. to plant a wrong expectation).
    pub fn set_output(&mut self, cycle: usize, port: &str, value: u32) -> Result<(), FlowError> {
        let (ins, mut outs) = self.row(cycle).ok_or_else(|| FlowError::BadArg {
            param: "cycle".into(),
            msg: format!("{cycle} >= {}", self.len()),
        })?;
        let k = self
            .outputs
            .iter()
            .position(|p| p.name == port)
            .ok_or_else(|| FlowError::BadArg {
                param: "port".into(),
                msg: format!("`{port}` is not an output"),
            })?;
        outs[k] = value;
        check_row(&self.outputs, &outs, "outputs")?;
        let base = cycle * self.words;
        self.rows[base..base + self.words]
            .iter_mut()
            .for_each(|w| *w = 0);
        let tmp = std::mem::take(&mut self.rows);
        let mut one = Vectors {
            rows: Vec::new(),
            ..self.clone()
        };
        one.push(&ins, &outs)?;
        self.rows = tmp;
        self.rows[base..base + self.words].copy_from_slice(&one.rows);
        Ok(())
    }

    /// Writes the hex file (see the [module format](self)).
    pub fn write_hex(&self, path: &Path) -> Result<VectorFile, FlowError> {
        let mut w = VectorWriter::create(path, &self.inputs, &self.outputs)?;
        for c in 0..self.len() {
            let (i, o) = self.row(c).expect("in range");
            w.push(&i, &o)?;
        }
        w.finish()
    }
}
