//! Ride analysis (placeholder: being written).
