//! contact (filled by the engine work).
