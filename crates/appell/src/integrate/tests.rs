//! Unit tests of the integration layer (see also `crates/appell/tests/integrate_*.rs`).
