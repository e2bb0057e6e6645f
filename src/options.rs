//! Every string option of the API, by the keyword it is given as, with the names it takes: the one declaration the
//! bindings export (`gearoma._core.OPTIONS`) and the Python layer checks against.

use crate::calibrate::{Family, Method as CalibrationMethod, Pairing};
use crate::modal::{Conjugate, Constraint, Mapping};
use crate::model::{BearingLaw, InputMember, PaperGeometry, PaperStage, Reference, WaveShape};
use crate::named::Named;
use crate::signal::{Amplitude, Detrend, Edge, MethodKind, Scaling, Window};
use crate::sim::{Sampling, SolverKind, Source};

/// (keyword, names) of every option, sorted by keyword. `quantity` is the first entry of a generic output
/// (`simulate_system(outputs=...)`).
pub fn lists() -> Vec<(&'static str, Vec<&'static str>)> {
    vec![
        ("amplitude", Amplitude::names()),
        ("bearings", BearingLaw::names()),
        ("calibration_method", CalibrationMethod::names()),
        ("conjugate", Conjugate::names()),
        ("constraint", Constraint::names()),
        ("detrend", Detrend::names()),
        ("edge", Edge::names()),
        ("family", Family::names()),
        ("geometry", PaperGeometry::names()),
        ("input_member", InputMember::names()),
        ("mapping", Mapping::names()),
        ("mesh_wave", WaveShape::names()),
        ("method", MethodKind::names()),
        ("pairing", Pairing::names()),
        ("quantity", Source::names()),
        ("reference", Reference::names()),
        ("scaling", Scaling::names()),
        ("solver", SolverKind::names()),
        ("stage", PaperStage::names()),
        ("stiffness_sampling", Sampling::names()),
        ("window", Window::names()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_are_sorted_and_unique_and_every_list_is_non_empty() {
        let lists = lists();
        assert!(lists.windows(2).all(|w| w[0].0 < w[1].0));
        assert!(lists.iter().all(|(_, names)| !names.is_empty()));
    }
}
