//! CSV output: a table of named columns, or rows streamed one at a time.
//!
//! ```text
//!  Table::from_columns([("t", &t), ("pos", &raw_u32), …])   (all columns checked)
//!        │ to_string()                 │ write(io::Write)
//!        ▼                             ▼
//!  "t,pos\n0,4294967295\n…"      RowWriter ──► header, then one line per row
//! ```
//!
//! # Rules
//! * The first line is the header: the column names joined by `,`. Then one
//!   line per row, every line ends in `\n`. Nothing is quoted, so a name
//!   must be non-empty and hold no comma, quote or line break, and names are
//!   unique.
//! * An `f64` is written with Rust's shortest round-trip form (`0.1`, `2`,
//!   `-3.5e-7`; `NaN`, `inf`, `-inf` when not finite): parsing it gives back
//!   the same bits. `u32`, `i32` and `u64` (raw register values) are written
//!   as exact integers, never through a float.
//! * Every column of a [`Table`] has the same length; otherwise the error
//!   names the column and both lengths. Every row given to a [`RowWriter`]
//!   has one value per header column.
//! * [`Table::write`] and [`RowWriter`] stream to any `io::Write`, so a long
//!   run needs no CSV text in memory; [`Table`]'s `Display` gives the text.

use std::fmt;
use std::io;

/// Why a CSV could not be made or written.
#[derive(Debug, thiserror::Error)]
pub(crate) enum CsvError {
    /// A table without columns.
    #[error("a CSV table needs at least one column")]
    NoColumns,
    /// A column name that would break the CSV.
    #[error("CSV column name `{0}` must be non-empty and contain no comma, quote or line break")]
    BadName(String),
    /// The same name twice.
    #[error("CSV column `{0}` appears twice")]
    Duplicate(String),
    /// Columns of different lengths.
    #[error("CSV column `{column}` has {len} rows, but column `{first}` has {rows}")]
    Length {
        /// The offending column.
        column: String,
        /// Its length.
        len: usize,
        /// The first column.
        first: String,
        /// The first column's length.
        rows: usize,
    },
    /// A streamed row of the wrong width.
    #[error("CSV row {row} has {got} values, but the header has {want} columns")]
    RowWidth {
        /// Row number, counting from 0 after the header.
        row: usize,
        /// Values given.
        got: usize,
        /// Header columns.
        want: usize,
    },
    /// The writer failed.
    #[error("writing CSV: {0}")]
    Io(#[from] io::Error),
}

/// One value of a row.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) enum Cell {
    /// A measurement, written in shortest round-trip form.
    F64(f64),
    /// A raw unsigned register value, written exactly.
    U32(u32),
    /// A raw signed register value, written exactly.
    I32(i32),
    /// A wide counter, written exactly.
    U64(u64),
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cell::F64(v) => write!(f, "{v}"),
            Cell::U32(v) => write!(f, "{v}"),
            Cell::I32(v) => write!(f, "{v}"),
            Cell::U64(v) => write!(f, "{v}"),
        }
    }
}

/// One column of a [`Table`]: borrowed values of one type.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) enum Column<'a> {
    /// Measurements.
    F64(&'a [f64]),
    /// Raw unsigned register values.
    U32(&'a [u32]),
    /// Raw signed register values.
    I32(&'a [i32]),
    /// Wide counters.
    U64(&'a [u64]),
}

impl Column<'_> {
    /// Number of values.
    pub(crate) fn len(&self) -> usize {
        match self {
            Column::F64(v) => v.len(),
            Column::U32(v) => v.len(),
            Column::I32(v) => v.len(),
            Column::U64(v) => v.len(),
        }
    }

    /// The value in row `k` (`k < len()`).
    fn cell(&self, k: usize) -> Cell {
        match self {
            Column::F64(v) => Cell::F64(v[k]),
            Column::U32(v) => Cell::U32(v[k]),
            Column::I32(v) => Cell::I32(v[k]),
            Column::U64(v) => Cell::U64(v[k]),
        }
    }
}

macro_rules! column_from {
    ($($t:ty => $v:ident),*) => {$(
        impl<'a> From<&'a [$t]> for Column<'a> {
            fn from(v: &'a [$t]) -> Self {
                Column::$v(v)
            }
        }
        impl<'a> From<&'a Vec<$t>> for Column<'a> {
            fn from(v: &'a Vec<$t>) -> Self {
                Column::$v(v)
            }
        }
    )*};
}
column_from!(f64 => F64, u32 => U32, i32 => I32, u64 => U64);

/// Checks one header name against the rules and the names before it.
fn check_name(name: &str, before: &[&str]) -> Result<(), CsvError> {
    if name.is_empty() || name.contains([',', '"', '\n', '\r']) {
        return Err(CsvError::BadName(name.to_string()));
    }
    if before.contains(&name) {
        return Err(CsvError::Duplicate(name.to_string()));
    }
    Ok(())
}

/// Writes `cells` as one CSV line.
fn line<F: fmt::Write>(f: &mut F, cells: impl Iterator<Item = impl fmt::Display>) -> fmt::Result {
    for (i, c) in cells.enumerate() {
        if i > 0 {
            f.write_char(',')?;
        }
        write!(f, "{c}")?;
    }
    f.write_char('\n')
}

/// `fmt::Write` onto an `io::Write`, keeping the first I/O error.
struct IoFmt<W: io::Write> {
    w: W,
    err: Option<io::Error>,
}

impl<W: io::Write> fmt::Write for IoFmt<W> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.w.write_all(s.as_bytes()).map_err(|e| {
            self.err = Some(e);
            fmt::Error
        })
    }
}

impl<W: io::Write> IoFmt<W> {
    /// The I/O error behind a `fmt::Error`.
    fn io_error(&mut self) -> CsvError {
        CsvError::Io(
            self.err
                .take()
                .unwrap_or_else(|| io::Error::other("formatting failed")),
        )
    }
}

/// A checked table of equally long named columns.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Table<'a> {
    cols: Vec<(&'a str, Column<'a>)>,
}

impl<'a> Table<'a> {
    /// A table of the given columns, in order; checks the names and that
    /// all columns have the first one's length.
    pub(crate) fn from_columns<I, C>(cols: I) -> Result<Table<'a>, CsvError>
    where
        I: IntoIterator<Item = (&'a str, C)>,
        C: Into<Column<'a>>,
    {
        let mut t = Table { cols: Vec::new() };
        for (name, c) in cols {
            t.push(name, c)?;
        }
        if t.cols.is_empty() {
            return Err(CsvError::NoColumns);
        }
        Ok(t)
    }

    /// Appends one column (same rules as [`Table::from_columns`]).
    pub(crate) fn push(
        &mut self,
        name: &'a str,
        col: impl Into<Column<'a>>,
    ) -> Result<(), CsvError> {
        let col = col.into();
        let names: Vec<&str> = self.cols.iter().map(|(n, _)| *n).collect();
        check_name(name, &names)?;
        if let Some((first, c0)) = self.cols.first() {
            if col.len() != c0.len() {
                return Err(CsvError::Length {
                    column: name.to_string(),
                    len: col.len(),
                    first: first.to_string(),
                    rows: c0.len(),
                });
            }
        }
        self.cols.push((name, col));
        Ok(())
    }

    /// Number of rows (0 for a table without columns).
    pub(crate) fn rows(&self) -> usize {
        self.cols.first().map_or(0, |(_, c)| c.len())
    }

    /// Streams the CSV to `w` (buffered here; `w` is flushed at the end).
    pub(crate) fn write<W: io::Write>(&self, w: W) -> Result<(), CsvError> {
        let names: Vec<&str> = self.cols.iter().map(|(n, _)| *n).collect();
        let mut rw = RowWriter::new(io::BufWriter::new(w), &names)?;
        let mut row = Vec::with_capacity(self.cols.len());
        for k in 0..self.rows() {
            row.clear();
            row.extend(self.cols.iter().map(|(_, c)| c.cell(k)));
            rw.row(&row)?;
        }
        rw.finish()?;
        Ok(())
    }

    fn fmt_rows<F: fmt::Write>(&self, f: &mut F) -> fmt::Result {
        line(f, self.cols.iter().map(|(n, _)| n))?;
        for k in 0..self.rows() {
            line(f, self.cols.iter().map(|(_, c)| c.cell(k)))?;
        }
        Ok(())
    }
}

/// The CSV text (header and every row).
impl fmt::Display for Table<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.fmt_rows(f)
    }
}

/// Streams a CSV row by row: the header on creation, then [`RowWriter::row`].
pub(crate) struct RowWriter<W: io::Write> {
    out: IoFmt<W>,
    width: usize,
    rows: usize,
}

impl<W: io::Write> RowWriter<W> {
    /// Checks the names and writes the header line to `w` (not buffered
    /// here: give a `BufWriter` for a file).
    pub(crate) fn new(w: W, names: &[&str]) -> Result<RowWriter<W>, CsvError> {
        if names.is_empty() {
            return Err(CsvError::NoColumns);
        }
        for (i, n) in names.iter().enumerate() {
            check_name(n, &names[..i])?;
        }
        let mut out = IoFmt { w, err: None };
        line(&mut out, names.iter()).map_err(|_| out.io_error())?;
        Ok(RowWriter {
            out,
            width: names.len(),
            rows: 0,
        })
    }

    /// Writes one row; it must have one value per header column.
    pub(crate) fn row(&mut self, cells: &[Cell]) -> Result<(), CsvError> {
        if cells.len() != self.width {
            return Err(CsvError::RowWidth {
                row: self.rows,
                got: cells.len(),
                want: self.width,
            });
        }
        line(&mut self.out, cells.iter()).map_err(|_| self.out.io_error())?;
        self.rows += 1;
        Ok(())
    }

    /// Flushes and gives the writer back.
    pub(crate) fn finish(mut self) -> Result<W, CsvError> {
        self.out.w.flush()?;
        Ok(self.out.w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(t: &Table<'_>) -> String {
        let mut v = Vec::new();
        t.write(&mut v).unwrap();
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn integer_columns_are_exact() {
        // 2^53 + 1 and u64::MAX have no exact f64: the integers must come
        // out digit for digit, as the decimal literals below spell them.
        let t = [0.5, -2.0];
        let raw = [u32::MAX, 7];
        let signed = [i32::MIN, -1];
        let wide = [(1u64 << 53) + 1, u64::MAX];
        let tab = Table::from_columns([
            ("t", Column::from(&t[..])),
            ("pos", Column::from(&raw[..])),
            ("vel", Column::from(&signed[..])),
            ("cycles", Column::from(&wide[..])),
        ])
        .unwrap();
        let want = "t,pos,vel,cycles\n\
                    0.5,4294967295,-2147483648,9007199254740993\n\
                    -2,7,-1,18446744073709551615\n";
        assert_eq!(text(&tab), want);
        assert_eq!(tab.to_string(), want);
        assert_eq!(tab.rows(), 2);
    }

    #[test]
    fn floats_round_trip_to_the_same_bits() {
        let v: [f64; 5] = [0.1, 1.0 / 3.0, -7.25e-300, 123456789.0, f64::MIN_POSITIVE];
        let tab = Table::from_columns([("x", &v[..])]).unwrap();
        let s = tab.to_string();
        let back: Vec<f64> = s.lines().skip(1).map(|l| l.parse().unwrap()).collect();
        assert_eq!(back.len(), v.len());
        for (a, b) in back.iter().zip(&v) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a} vs {b}");
        }
        let nf = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let s = Table::from_columns([("y", &nf[..])]).unwrap().to_string();
        assert_eq!(s, "y\nNaN\ninf\n-inf\n");
    }

    #[test]
    fn length_mismatch_names_the_column() {
        let a = vec![1.0, 2.0, 3.0];
        let b = vec![1u32, 2];
        let e = Table::from_columns([("t", Column::from(&a)), ("raw", Column::from(&b))])
            .unwrap_err()
            .to_string();
        assert_eq!(e, "CSV column `raw` has 2 rows, but column `t` has 3");
    }

    #[test]
    fn bad_names_are_refused() {
        let a = [1.0];
        for bad in ["", "a,b", "q\"", "x\ny"] {
            let e = Table::from_columns([(bad, &a[..])])
                .unwrap_err()
                .to_string();
            assert_eq!(
                e,
                format!(
                    "CSV column name `{bad}` must be non-empty and contain no comma, quote or \
                     line break"
                )
            );
        }
        let e = Table::from_columns([("t", &a[..]), ("t", &a[..])])
            .unwrap_err()
            .to_string();
        assert_eq!(e, "CSV column `t` appears twice");
        let none: [(&str, &[f64]); 0] = [];
        let e = Table::from_columns(none).unwrap_err().to_string();
        assert_eq!(e, "a CSV table needs at least one column");
        assert_eq!(
            RowWriter::new(Vec::new(), &[]).err().unwrap().to_string(),
            "a CSV table needs at least one column"
        );
    }

    #[test]
    fn row_writer_streams_and_checks_width() {
        let mut w = RowWriter::new(Vec::new(), &["t", "code"]).unwrap();
        w.row(&[Cell::F64(0.25), Cell::I32(-5)]).unwrap();
        let e = w.row(&[Cell::F64(1.0)]).unwrap_err().to_string();
        assert_eq!(e, "CSV row 1 has 1 values, but the header has 2 columns");
        w.row(&[Cell::F64(1.0), Cell::U64(3)]).unwrap();
        let bytes = w.finish().unwrap();
        assert_eq!(String::from_utf8(bytes).unwrap(), "t,code\n0.25,-5\n1,3\n");
    }

    #[test]
    fn io_errors_are_reported() {
        struct Full;
        impl io::Write for Full {
            fn write(&mut self, _: &[u8]) -> io::Result<usize> {
                Err(io::Error::new(io::ErrorKind::StorageFull, "disk full"))
            }
            fn flush(&mut self) -> io::Result<()> {
                Ok(())
            }
        }
        let a = [1.0, 2.0];
        let e = Table::from_columns([("t", &a[..])])
            .unwrap()
            .write(Full)
            .unwrap_err();
        assert!(matches!(&e, CsvError::Io(x) if x.kind() == io::ErrorKind::StorageFull));
        assert_eq!(e.to_string(), "writing CSV: disk full");
    }
}
