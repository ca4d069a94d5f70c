//! The simulation: state, time loop, and the experiments built on it.
