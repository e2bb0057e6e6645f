//! Signal processing on measured or simulated records: spectral windows and the STFT spectrogram; order
//! tracking (tacho → shaft angle, angle-domain resampling, order maps, order functions, Vold–Kalman).
//!
//! Layout: `window` and `spectrogram` (spectral analysis); `pulse_levels` (trigger levels that follow a
//! baseline), `tacho` (edges, cleaning) and `pulse_timing` (its timing tests), `spline` and `banded` (smoothing
//! splines on banded systems) and `angle` (the shaft-angle model t(θ)); `kaiser` (Bessel I₀ and the
//! Kaiser-windowed sinc), `halfband` (decimation by two) and `resample` (angle-domain resampling); `order`
//! (blocks, COT order maps), `phasor`, `tvdft` and `vold_kalman` (order estimators), and `tracking` (the order
//! map and order functions as the bindings call them); `ridge` (the STFT ridge of an order family),
//! `tacholess` (shaft angles from a speed trace or from the vibration) and `detect` (significant orders of an
//! order map, grouped into families).

mod angle;
mod banded;
mod detect;
mod edge_phase;
mod halfband;
mod kaiser;
mod order;
mod phasor;
mod pulse_levels;
mod pulse_timing;
mod resample;
mod ridge;
mod spectrogram;
mod spline;
mod tacho;
mod tacholess;
mod tracking;
mod tvdft;
mod vold_kalman;
mod window;

pub use angle::{ShaftAngle, TachoOptions};
pub use detect::{detect as detect_orders, group as group_orders, speed_span, DetectOptions, Detected, FamilyFit};
pub use order::{Amplitude, Blocks};
pub use resample::AnglePlan;
pub use ridge::{track as track_ridge, Family, Ridge, RidgeOptions};
pub use spectrogram::{Detrend, Scaling, SpectrogramPlan};
pub use tacho::{CleaningReport, Edge};
pub use tacholess::{angle_from_speed_trace, angle_from_vibration, Refinement, Tacholess};
pub use tracking::{order_functions, order_map_of, BlockOptions, Method, MethodKind, OrderFunctions, OrderMap};
pub use tvdft::SampleAngles;
pub use vold_kalman::{vold_kalman, vold_kalman_envelopes, Bandwidth, Envelopes};
pub use window::Window;

/// The Kaiser-windowed low-pass design, for the simulation's decimator.
pub(crate) use kaiser::lowpass;
