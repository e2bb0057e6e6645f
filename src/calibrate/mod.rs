//! Model updating (docs/calibration.md): the bench's parameter groups scaled by log factors so that its modes match
//! identified ones, by pairing ([`pairing`]), trust-region least squares with the analytic Jacobian ([`trust`],
//! [`problem`]) and the posterior uncertainty ([`fit`]). Binding-free, like `model` and `sim`.

mod fit;
mod pairing;
mod problem;
mod trust;

pub use fit::{Calibrator, Uncertainty};
pub use pairing::{multiplets, Family, Multiplet, Pairing, TargetShapes};
pub use problem::{Evaluation, LoadEvaluation, LoadTargets, Problem, MAX_GROUPS, MAX_LOADS, MAX_TARGETS};
pub use trust::{Method, Settings, Status};
