//! geometry (filled by the engine work).
