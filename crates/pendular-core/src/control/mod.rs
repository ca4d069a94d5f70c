//! control (filled by the engine work).
