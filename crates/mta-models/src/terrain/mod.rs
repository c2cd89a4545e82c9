//! Terrain height fields (placeholder: being written).
