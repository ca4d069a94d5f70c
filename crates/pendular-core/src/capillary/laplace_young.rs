//! Exact Laplace-Young capillary bridge solver (filled by the capillary work).
