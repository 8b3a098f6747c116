//! Text to expressions (being written).
