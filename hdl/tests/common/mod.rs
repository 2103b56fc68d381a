//! Helpers shared by the block equivalence tests.

use jcservo_hdl::flow::{self, WorkDir};
use rust_hdl::prelude::{check_all, generate_verilog, Block};

/// rust-hdl's structural checks (every input driven, no combinational loop,
/// no input written) pass on `uut`, and rust-hdl's own Verilog for it
/// compiles with Icarus Verilog. A missing `iverilog` is a failure
/// ([`flow::FlowError::ToolMissing`]).
pub fn passes_rust_hdl_checks_and_iverilog<B: Block>(mut uut: B, tag: &str) {
    uut.connect_all();
    check_all(&uut).unwrap();
    let v = generate_verilog(&uut);
    assert!(
        v.contains("module top"),
        "{tag}: no top module in the Verilog"
    );
    let wd = WorkDir::new(&format!("rust-hdl-{tag}")).unwrap();
    let src = wd.write("top.v", &v).unwrap();
    let args = vec![
        "-o".into(),
        "top.vvp".into(),
        src.to_string_lossy().into_owned(),
    ];
    let run = flow::run_tool(wd.path(), "iverilog.log", "iverilog", &args)
        .unwrap_or_else(|e| panic!("{tag}: {e}"));
    if !run.success {
        wd.mark_keep();
        panic!("{tag}: iverilog rejected the Verilog:\n{}", run.tail(40));
    }
}
