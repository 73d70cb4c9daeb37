//! Test-only crate; the cross-check lives in `tests/`.
