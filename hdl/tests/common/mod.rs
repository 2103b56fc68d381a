//! Helpers shared by the block equivalence tests.

use rust_hdl::prelude::{check_all, generate_verilog, Block};

/// rust-hdl's structural checks (every input driven, no combinational loop,
/// no input written) pass on `uut`, and rust-hdl's own Verilog for it
/// compiles with Icarus Verilog. Fails loudly when `iverilog` is missing.
pub fn passes_rust_hdl_checks_and_iverilog<B: Block>(mut uut: B, tag: &str) {
    uut.connect_all();
    check_all(&uut).unwrap();
    let v = generate_verilog(&uut);
    assert!(
        v.contains("module top"),
        "{tag}: no top module in the Verilog"
    );
    let dir = std::env::temp_dir().join(format!("jcservo_{tag}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = dir.join("top.v");
    std::fs::write(&src, &v).unwrap();
    let out = std::process::Command::new("iverilog")
        .arg("-o")
        .arg(dir.join("top.vvp"))
        .arg(&src)
        .output()
        .unwrap_or_else(|e| {
            panic!("iverilog is required for this test (scripts/test.sh installs it): {e}")
        });
    assert!(
        out.status.success(),
        "{tag}: iverilog rejected the Verilog:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
