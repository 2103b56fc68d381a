//! Cross-crate test support for jcservo (see `tests/tests/`).
