//! neighbor (filled by the engine work).
