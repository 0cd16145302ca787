//! Output: everything the solver writes to disk.
//!
//! | file | job |
//! | --- | --- |
//! | [`atomic`] | write to `name.tmp`, then rename: no half-written file ever carries the final name |
//! | [`vtk`] | `.vtu` particle frames (VTK XML UnstructuredGrid, one VTK_VERTEX per particle) |
//! | [`pvd`] | `.pvd` time collection, rewritten after every frame |
//! | [`pvtu`] | `.pvtu` index of a frame written as one `.vtu` piece per rank |
//! | [`vtk_read`] | minimal reader for our `.vtu` (tests, solver integration tests, user tools) |
//! | [`csv`] | time-series CSV, whole file rewritten atomically at each flush |
//! | [`summary`] | `summary.json` run statistics |
//! | [`plot`] | PNG x–y plots (plotters, bitmap backend) |
//!
//! All writers go through [`atomic`], and all errors carry the path.
//!
//! VTK encoding choice: inline base64 (`format="binary"`,
//! `header_type="UInt64"`, uncompressed), with a hand-written base64 encoder
//! rather than a new dependency. Raw appended data would be smaller and
//! slightly faster, but makes the file invalid XML, which XML-based readers
//! (meshio) cannot parse. See [`vtk`] for details.
//!
//! Checked by hand (not part of the test suite, which needs no Python):
//! meshio 5.3.5 reads the 1000-point round-trip file and a 1M-point frame
//! (`benches/vtk_output.rs`) with every array bit-identical (scalars as shape
//! `(n,)`, vectors `(n, 3)`, Int32/Int64/UInt8 dtypes kept, one `vertex` cell
//! block); VTK 9.7.2's `vtkXMLUnstructuredGridReader` (ParaView's reader)
//! reads the same files with no error and identical arrays. The `.pvd` could
//! not be machine-checked (the pip VTK has no PVD reader); it follows the
//! ParaView collection format. Speed: a 1M-point frame with 4 arrays
//! (109 MB) writes in ~0.5 s on one core.

pub mod atomic;
pub mod average;
pub mod csv;
pub mod plot;
pub mod probes;
pub mod pvd;
pub mod pvtu;
pub mod summary;
pub mod vtk;
pub mod vtk_read;

pub use atomic::{write_atomic, write_atomic_synced, AtomicWriter};
pub use csv::{read_csv, TimeSeriesCsv};
pub use plot::{plot_xy, Series, Style};
pub use pvd::{PvdCollection, PvdEntry};
pub use pvtu::{pvtu_pieces, write_pvtu};
pub use summary::{write_json, RunSummary};
pub use vtk::{pad_xyz, write_vtu, Field, PointCloud};
pub use vtk_read::{read_vtu, DataArray, VtuFile};
