//! Signal processing on measured or simulated records: spectral windows and the STFT spectrogram; order
//! tracking (tacho → shaft angle, angle-domain resampling, order maps, order functions, Vold–Kalman).

pub mod angle;
pub mod banded;
pub mod halfband;
pub mod order;
pub mod phasor;
pub mod resample;
pub mod spectrogram;
pub mod spline;
pub mod tacho;
pub mod tracking;
pub mod tvdft;
pub mod vold_kalman;
pub mod window;
