//! Per-bridge microstructure tensors (filled by the capillary work).
