//! Random packings: seeded generation of non-overlapping spheres in a periodic cell.
