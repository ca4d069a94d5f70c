//! integrate (filled by the engine work).
