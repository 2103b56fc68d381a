//! The raw side of the co-simulation's rows: per interrupt one [`RegRow`]
//! (the registers the firmware read, the code it wrote, the DAC state), and
//! [`RegTrace`], the rows as columns.
//!
//! The columns are declared once, in the table below: the row, the trace,
//! the trace's push, and the `trace.csv` columns ([`RegTrace::CSV_NAMES`],
//! [`RegTrace::csv_columns`]) all follow from it.
//!
//! ```text
//!  interrupt k ──► RegRow { position, …, irq_cycle, dac_write_cycle } ──push──► RegTrace (one Vec per column)
//!                  └──────── trace.csv columns ────────┘  (dac_write_cycle: not in the file)
//! ```

/// One column of [`RegTrace`] as `trace.csv` writes it: its values, by type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RegColumn<'a> {
    /// Signed register values.
    I32(&'a [i32]),
    /// Unsigned register values.
    U32(&'a [u32]),
    /// Wide counters (cycles).
    U64(&'a [u64]),
    /// Voltages.
    F64(&'a [f64]),
}

macro_rules! reg_columns {
    (
        csv { $( $(#[$cdoc:meta])* $c:ident: $ct:ty => $ck:ident, )* }
        extra { $( $(#[$xdoc:meta])* $x:ident: $xt:ty, )* }
    ) => {
        /// The raw side of one row: what one interrupt read and wrote, and
        /// the DAC state after it (all 0, DAC_CODE 0x8000, when the
        /// firmware did not run).
        #[derive(Debug, Clone, Copy, Default, PartialEq)]
        pub struct RegRow {
            $( $(#[$cdoc])* pub $c: $ct, )*
            $( $(#[$xdoc])* pub $x: $xt, )*
        }

        /// The raw side of each row, one vector per column.
        #[derive(Debug, Clone, Default, PartialEq)]
        pub struct RegTrace {
            $( $(#[$cdoc])* pub $c: Vec<$ct>, )*
            $( $(#[$xdoc])* pub $x: Vec<$xt>, )*
        }

        impl RegTrace {
            /// The names of the `trace.csv` columns, in order.
            pub const CSV_NAMES: &'static [&'static str] = &[$( stringify!($c) ),*];

            /// Appends one row.
            pub fn push(&mut self, r: &RegRow) {
                $( self.$c.push(r.$c); )*
                $( self.$x.push(r.$x); )*
            }

            /// The `trace.csv` columns ([`Self::CSV_NAMES`]) with their
            /// values, in order.
            pub fn csv_columns(&self) -> Vec<(&'static str, RegColumn<'_>)> {
                vec![$( (stringify!($c), RegColumn::$ck(&self.$c)) ),*]
            }
        }
    };
}

reg_columns! {
    csv {
        /// POSITION read.
        position: i32 => I32,
        /// VELOCITY read.
        velocity: i32 => I32,
        /// STATUS read.
        status: u32 => U32,
        /// EDGE_TIME read.
        edge_time: u32 => U32,
        /// TICK_TIME read.
        tick_time: u32 => U32,
        /// DAC_CODE written (0x8000 also when none was written).
        dac_code: u32 => U32,
        /// `drv_enable` at t_k.
        drv_enable: u32 => U32,
        /// DAC output at t_k, V.
        v_dac: f64 => F64,
        /// The `dsp_irq` edge cycle of the row.
        irq_cycle: u64 => U64,
    }
    extra {
        /// Cycle in which the core took the row's DAC_CODE write (the first
        /// cycle `emif_awe_n` is high again); 0 when the row wrote none.
        dac_write_cycle: u64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(k: u32) -> RegRow {
        RegRow {
            position: k as i32 - 3,
            status: k,
            irq_cycle: u64::from(k) * 10,
            dac_write_cycle: u64::from(k) * 10 + 7,
            v_dac: f64::from(k) * 0.5,
            ..RegRow::default()
        }
    }

    #[test]
    fn csv_columns_follow_the_names_and_leave_out_the_write_cycle() {
        let mut t = RegTrace::default();
        t.push(&row(2));
        let cols = t.csv_columns();
        let names: Vec<&str> = cols.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, RegTrace::CSV_NAMES);
        assert!(!names.contains(&"dac_write_cycle"));
        assert_eq!(cols[0].1, RegColumn::I32(&[-1]));
        assert_eq!(cols[7], ("v_dac", RegColumn::F64(&[1.0])));
        assert_eq!(cols[8], ("irq_cycle", RegColumn::U64(&[20])));
        assert_eq!(t.dac_write_cycle, [27]);
    }
}
