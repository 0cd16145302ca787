//! mpsbem: a dimension-generic MPS solver with mirror-particle walls.
//!
//! Data flows one way: case file → [`case`] (parse, `--set`, validate) →
//! `Setup<D>` → [`sim::Simulation`] (the step loop over [`mps`]) → [`output`].
//! The dimension is read once, in `main`, which calls `run::<2>` or
//! `run::<3>`; below that everything is generic over `const D: usize`.
//!
//! Rooms:
//! - [`dim`]: `Vector<D>` and the per-dimension trait;
//! - [`kernel`]: the MPS weight, `n0` and `λ` from the initial lattice;
//! - [`particles`]: `Particles<D>`, a structure of arrays;
//! - [`neighbors`]: cell-list search over D;
//! - [`geometry`]: shapes → wall markers, fluid fill;
//! - [`boundary`]: wall markers and their mirror particles;
//! - [`mps`]: operators, PPE, the time step;
//! - [`linalg`]: sparse matrices, BiCGSTAB, Jacobi/ILU(0)/AMG;
//! - [`parallel`]: the `Comm` trait (serial, thread ranks, MPI behind feature
//!   `mpi`), slab decomposition, halo exchange, migration;
//! - [`output`]: VTK, CSV, JSON writers (atomic), PNG plots, probes;
//! - [`bem`]: the boundary-element far field (linear potential flow,
//!   inverted once) and the pure-BEM wave tank;
//! - [`coupling`]: the MPS–BEM junction (particle pressure → far-field φ,
//!   far-field velocity → the band's moving lower boundary);
//! - [`case`]: the RON schema, loading, checked setup;
//! - [`sim`]: `Simulation<D>`, the run loop, progress, summary;
//! - [`study`]: parameter studies over `--set` variations, their metrics.
pub mod bem;
pub mod boundary;
pub mod case;
pub mod coupling;
pub mod dim;
pub mod exit;
pub mod geometry;
pub mod kernel;
pub mod linalg;
pub mod mps;
pub mod neighbors;
pub mod output;
pub mod parallel;
pub mod particles;
pub mod sim;
pub mod study;
