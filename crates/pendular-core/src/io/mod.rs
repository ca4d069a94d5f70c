//! io (filled by the engine work).

pub mod table_cache;
