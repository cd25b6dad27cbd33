//! Ballista: an explicit Eulerian (Lagrange + remap) hydrocode whose every pass runs as a
//! WGSL compute kernel with a CPU twin of the same name.

// The CPU passes index arrays exactly like their WGSL twins (k = m·N + c), on purpose.
#![allow(clippy::needless_range_loop)]

pub mod ballistic;
pub mod bench;
pub mod check;
pub mod checkpoint;
pub mod cpu;
pub mod deck;
pub mod decomp;
pub mod derived;
pub mod diagnostics;
pub mod flops;
pub mod gpu;
pub mod layout;
pub mod materials;
pub mod memory;
pub mod model;
#[cfg(feature = "mpi")]
pub mod mpi_transport;
pub mod output;
pub mod passes;
pub mod progress;
pub mod real;
pub mod run;
pub mod scene;
pub mod schedule;
pub mod solver;
pub mod study;
pub mod watchdog;
pub mod wgsl;
