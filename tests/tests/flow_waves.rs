//! The benches' waveform option (`Bench::run_with_waves`) on the fixture
//! design: Icarus and GHDL each write their own VCD, which the `vcd` crate
//! parses; in it the DUT's counter output `q`, cycle by cycle, is the Rust
//! reference model's (`jcservo_tests::fixture::Model`), the clock has one
//! rising edge per cycle, and the DUT's sub-instances are there. Without
//! the option no waveform is reported; bad waveform paths are errors.

use jcservo_hdl::flow::{Bench, FlowError, SimOutcome, VhdlPortStyle, WorkDir};
use jcservo_tests::fixture::{self, Model};
use jcservo_tests::Rng;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use vcd::{Command, ScopeItem, Value};

const CYCLES: u64 = 3_000;

/// The model's `q` per cycle, and the vector file.
fn vectors(wd: &WorkDir) -> (Vec<u32>, jcservo_hdl::flow::VectorFile) {
    let mut v = jcservo_hdl::flow::Vectors::new(&fixture::inputs(), &fixture::outputs()).unwrap();
    let (mut m, mut rng, mut q) = (Model::new(), Rng::new(11), Vec::new());
    for c in 0..CYCLES {
        let i = fixture::stimulus(&mut rng, c);
        let o = m.step(&i);
        q.push(o[0]);
        v.push(&i, &o).unwrap();
    }
    (q, v.write_hex(&wd.path().join("v.hex")).unwrap())
}

/// (value of `dut.q` during each cycle, clock rises, DUT sub-scopes).
fn read(path: &Path) -> (Vec<Option<u64>>, u64, Vec<String>) {
    let mut p = vcd::Parser::new(BufReader::new(File::open(path).unwrap()));
    let h = p.parse_header().unwrap();
    let (n, unit) = h.timescale.unwrap();
    let per_ns = unit.divisor() / 1_000_000_000 / u64::from(n);
    let dut = h.find_scope(&["tb_fixture_top", "dut"]).expect("tb.dut");
    let code = |name: &str| {
        dut.items
            .iter()
            .find_map(|it| match it {
                // Icarus: `q [7:0]` (index split off); GHDL: `q[7:0]`
                ScopeItem::Var(v) if v.reference.split('[').next() == Some(name) => Some(v.code),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no dut.{name}"))
    };
    let (clk, q) = (code("clk"), code("q"));
    let subs = dut
        .items
        .iter()
        .filter_map(|it| match it {
            ScopeItem::Scope(s) => Some(s.identifier.clone()),
            _ => None,
        })
        .collect();
    let (mut cur_q, mut cur_clk, mut rises, mut out) = (None, None, 0, Vec::new());
    for cmd in p {
        match cmd.unwrap() {
            // cycle n's value is final once time passes 2n ns
            Command::Timestamp(t) => {
                while ((2 * out.len() as u64) * per_ns) < t {
                    out.push(cur_q);
                }
            }
            Command::ChangeScalar(id, v) if id == clk => {
                if cur_clk == Some(Value::V0) && v == Value::V1 {
                    rises += 1;
                }
                cur_clk = Some(v);
            }
            Command::ChangeVector(id, v) if id == q => {
                cur_q = v.iter().try_fold(0u64, |a, b| match b {
                    Value::V0 => Some(a << 1),
                    Value::V1 => Some((a << 1) | 1),
                    _ => None,
                });
            }
            _ => {}
        }
    }
    (out, rises, subs)
}

fn waves_on(bench: Bench, label: &str) {
    let wd = WorkDir::new(label).unwrap();
    let (q, vf) = vectors(&wd);
    let plain = bench.run(&vf).unwrap();
    assert_eq!(plain.outcome, SimOutcome::Pass { cycles: CYCLES });
    assert_eq!(plain.waves, None, "{label}: no waveform unless asked");
    let w = wd.path().join("own.vcd");
    let r = bench.run_with_waves(&vf, &w).unwrap();
    assert_eq!(r.outcome, SimOutcome::Pass { cycles: CYCLES });
    assert_eq!(r.waves.as_deref(), Some(w.as_path()));
    let (got, rises, subs) = read(&w);
    assert_eq!(rises, CYCLES, "{label}: one rising edge per cycle");
    assert!(
        got.len() as u64 >= CYCLES - 1,
        "{label}: {} cycles in the VCD",
        got.len()
    );
    for (n, g) in got.iter().enumerate().take(CYCLES as usize) {
        assert_eq!(*g, Some(u64::from(q[n])), "{label}: q in cycle {n}");
    }
    for s in ["u_counter", "u_adder"] {
        assert!(
            subs.iter().any(|x| x == s),
            "{label}: no dut.{s} in {subs:?}"
        );
    }
    let e = bench.run_with_waves(&vf, Path::new("rel.vcd")).unwrap_err();
    assert!(matches!(e, FlowError::BadArg { .. }));
    assert_eq!(
        e.to_string(),
        "invalid argument `waves`: `rel.vcd` must be an absolute path (the simulator runs in its work directory)"
    );
    let e = bench
        .run_with_waves(&vf, Path::new("/tmp/a\"b.vcd"))
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid argument `waves`: `/tmp/a\"b.vcd` must not contain quotes, backslashes or newlines"
    );
}

#[test]
fn icarus_writes_its_own_vcd_of_the_dut() {
    let d = fixture::design().unwrap();
    waves_on(
        Bench::icarus(&fixture::verilog(), &d).unwrap(),
        "waves-icarus",
    );
}

#[test]
fn ghdl_writes_its_own_vcd_of_the_dut() {
    let d = fixture::design().unwrap();
    let b = Bench::ghdl(&fixture::vhdl(), &d, VhdlPortStyle::default()).unwrap();
    waves_on(b, "waves-ghdl");
}
