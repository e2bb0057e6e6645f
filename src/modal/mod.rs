//! Modal parameter estimation: poly-reference LSCF (PolyMAX) on any frequency grid, LSCE in the time domain,
//! LSFD for residues and mode shapes, the stabilization labels and the selection of modes, the first-order
//! uncertainty of pLSCF poles, and the linear assignment that tracks modes. Poles are λ in rad/s with Re λ < 0 for
//! stable modes; frequency |λ|/2π in Hz, damping ratio −Re λ/|λ|.

mod assign;
mod data;
mod linalg;
mod lsce;
mod lsfd;
mod moments;
mod plscf;
mod refine;
mod refine_bands;
mod roots;
mod select;
mod uncertainty;
mod zmap;

pub use assign::linear_assignment;
pub use data::{FrfSet, GroupData};
pub use lsce::lsce;
pub use lsfd::{lsfd, Conjugate, Residues};
pub use plscf::{plscf, Constraint, Diagram, OrderPoles, PlscfOptions};
pub use refine::{refine, RefineGroup, RefineOptions, Refined};
pub use refine_bands::{refine_bands, BandRefined};
pub use select::{labels, select, Label, LabelOptions, PoleRef, SelectOptions, Selected};
pub use uncertainty::{mode_std, pole_std, NoiseOptions};
pub use zmap::{Mapping, ZMap};
