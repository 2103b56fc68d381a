//! Simulator, lint, formal and synthesis flows over the generated HDL (work in progress).
