//! Integration tests of urkin-export: every format read back by an independent reader, plus the
//! atomic-write guarantees.

mod atomic;
mod common;
mod format;
mod mcap_out;
mod table;
mod urscript;
