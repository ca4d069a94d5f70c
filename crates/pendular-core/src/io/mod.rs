//! io (filled by the engine work).
