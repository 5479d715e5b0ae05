//! Generated documentation (placeholder).
