//! Error-controlled capillary bridge table (filled by the capillary work).
