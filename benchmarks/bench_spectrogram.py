"""gearoma.spectrogram vs scipy.signal.spectrogram: 1e6 samples, 4096-sample frames, 75 % overlap."""

import numpy as np
import scipy.signal as ss

import gearoma

NAME = "STFT spectrogram (1e6 samples, 4096-sample Hamming frames, 75 % overlap)"


def run(h):
    fs = 25_600.0
    x = np.random.default_rng(0).standard_normal(1_000_000)
    res = fs / 4096

    def ours():
        return gearoma.spectrogram(x, fs, resolution=res, window="hamming", overlap=0.75)

    def ref():
        return ss.spectrogram(x, fs, window="hamming", nperseg=4096, noverlap=3072, scaling="spectrum")

    err = np.max(np.abs(ours()[2] - ref()[2])) / np.max(ref()[2])
    case = "1e6 samples"
    h.time(case, "scipy.signal.spectrogram", ref)
    for threads in (1, 2):
        gearoma.set_num_threads(threads)
        h.time(
            case, f"gearoma, {threads} thread{'s' if threads > 1 else ''}", ours, baseline="scipy.signal.spectrogram"
        )
    gearoma.set_num_threads(0)
    h.note(f"max |gearoma − scipy| / max(scipy) = {err:.1e}")
