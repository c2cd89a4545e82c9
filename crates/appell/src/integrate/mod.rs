//! Time integration (placeholder: being written).
