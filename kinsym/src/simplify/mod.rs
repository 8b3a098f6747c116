//! Canonical normal form (being written).
