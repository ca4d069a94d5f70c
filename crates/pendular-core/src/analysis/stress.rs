//! Love-Weber stresses, fabric and coordination (filled by the engine work).
