//! Signal processing on measured or simulated records: spectral windows and the STFT spectrogram.

pub mod spectrogram;
pub mod window;
