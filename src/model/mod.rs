//! The bench model (docs/model.md): parameters and presets, assembly of M, K_fixed and the mesh vectors V with
//! K(t) = K_fixed + V diag(k(t)) Vᵀ, time-varying mesh stiffness, kinematics and orders, eigen-analysis with
//! symmetry classes, and the static state under load.
//!
//! Layout: `params` (named parameters, checks), `presets` (paper, Lin–Parker), `geometry` (ISO nominal contact),
//! `elements` and `assembly`, `symmetry` and `modes` (eigen-analysis), `statics`, `bearings` (load-dependent
//! bearing stiffness), `damping` (Rayleigh or modal), `kinematics`, `mesh_stiffness`, and the two models `bench`
//! and `stage`.

mod assembly;
mod bearings;
mod bench;
mod damping;
mod elements;
mod geometry;
mod kinematics;
mod mesh_stiffness;
mod modes;
mod params;
mod presets;
mod sensitivity;
mod stage;
mod statics;
mod symmetry;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_updating;

pub use assembly::DOF_NAMES;
pub use bearings::{BearingLaw, BearingLoad, BearingParams, BEARING_BODIES};
pub use bench::{Bench, StaticState};
pub use damping::Damping;
pub use geometry::NominalContact;
pub use kinematics::{Kinematics, Member, Reference};
pub use mesh_stiffness::{MeshSchedule, MeshWave};
pub use modes::{ModalOptions, ModeKind, Modes};
pub use params::{
    BenchParams, Body, InputMember, ParamValue, ShaftParams, StageParams, StageWave, WaveShape, STAGE_NAMES,
};
pub use presets::{PaperGeometry, PaperStage};
pub use stage::Stage;
