//! Printers (being written).
