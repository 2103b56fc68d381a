//! Typed Verilog/VHDL emitters over rust-hdl's AST (work in progress).
