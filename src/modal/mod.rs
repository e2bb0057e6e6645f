//! Modal parameter estimation: poly-reference LSCF (PolyMAX) on any frequency grid, LSCE in the time domain,
//! and LSFD for residues and mode shapes. Poles are λ in rad/s with Re λ < 0 for stable modes; frequency
//! |λ|/2π in Hz, damping ratio −Re λ/|λ|.

mod data;
mod linalg;
mod lsce;
mod lsfd;
mod moments;
mod plscf;
mod roots;
mod zmap;

pub use data::{FrfSet, GroupData};
pub use lsce::lsce;
pub use lsfd::{lsfd, Conjugate, Residues};
pub use plscf::{plscf, Constraint, Diagram, OrderPoles, PlscfOptions};
pub use zmap::{Mapping, ZMap};
