"""Tacholess speed: gearoma's order-family ridge (ShaftAngle.from_vibration) vs a NumPy/SciPy ridge reference
(the STFT peak per frame of the strongest order, smoothed), on simulated run-ups of the paper bench (400 N·m,
10 s, the two ring sensors, 5 mm/s² rms sensor noise): speed accuracy over 150–950 rpm, order-function amplitude
against the tacho-based one, OBMA frequencies against the tacho-based analysis, and time."""

import numpy as np
import scipy.signal as ss
from harness import load_average

import gearoma

NAME = "Tacholess speed and angle (bench run-ups 0→1000 and 100→1000 rpm, 10 s, 400 N·m, 2 ring sensors)"
CHANNELS = ("T.ring.tangential", "R.ring.tangential")
BENCH = gearoma.Bench.paper(400.0)
GMF, CARRIER = BENCH.gear_mesh_order(), BENCH.orders()["carrier"]
STRONGEST = 5 * GMF - CARRIER  # the strongest line on the fixed ring sensors
RPM_RANGE = (50.0, 1100.0)
REFERENCE = "SciPy STFT peak per frame, smoothed"
FOLLOWED = "SciPy STFT peak followed from a given point, smoothed"
GIVEN_AT = 5.0  # s: the followed reference starts from the true speed here
SEEDS = (3, 4, 5)  # OBMA comparison: run-ups per speed profile


def simulate(start: float, seed: int):
    return gearoma.simulate_runup(
        BENCH, rpm=(start, 1000.0), duration=10.0, outputs=list(CHANNELS), noise=0.005, seed=seed, progress=False
    )


def stft_power(x, fs, frame_s):
    """Frame times, frequencies and the power spectrum summed over the channels (Hann, hop a quarter, padded 2×)."""
    nper = round(frame_s * fs)
    f, t, z = ss.stft(x, fs, window="hann", nperseg=nper, noverlap=nper - nper // 4, nfft=2 * nper, boundary=None)
    return t, f, np.sum(np.abs(z) ** 2, axis=0)


def peak(f, p, lo, hi):
    """Frequency of the highest bin of `p` in [lo, hi] Hz, refined by a parabola through the log power."""
    band = np.flatnonzero((f >= lo) & (f <= hi))
    k = int(np.clip(band[np.argmax(p[band])], 1, f.size - 2))
    l0, l1, l2 = np.log(p[k - 1 : k + 2] + 1e-300)
    den = l0 - 2 * l1 + l2
    return f[k] + (np.clip(0.5 * (l0 - l2) / den, -0.5, 0.5) if den < 0 else 0.0) * (f[1] - f[0])


def smoothed_angle(t, rpm):
    """Savitzky–Golay smoothing (2nd order, 9 frames) of a per-frame speed, integrated."""
    return gearoma.ShaftAngle.from_rpm(t, np.maximum(ss.savgol_filter(rpm, 9, 2), RPM_RANGE[0]))


def reference_angle(x, fs, frame_s):
    """The classic ridge: per frame, the highest bin between the strongest order's frequencies at the ends of the
    speed range, over the order; smoothed and integrated."""
    t, f, p = stft_power(x, fs, frame_s)
    lo, hi = (STRONGEST * r / 60.0 for r in RPM_RANGE)
    return smoothed_angle(t, np.array([peak(f, p[:, i], lo, hi) for i in range(t.size)]) / STRONGEST * 60.0)


def followed_angle(x, fs, frame_s, t0, rpm0, step=0.03):
    """The ridge followed from a given point (time `t0`, speed `rpm0`, as rpmtrack takes one): per frame, the
    highest bin of the strongest order within ±`step` of the previous frame's speed, forwards and backwards."""
    t, f, p = stft_power(x, fs, frame_s)
    rpm = np.empty(t.size)
    i0 = int(np.argmin(np.abs(t - t0)))
    for order in (range(i0, t.size), range(i0, -1, -1)):
        s = rpm0
        for i in order:
            lo, hi = STRONGEST * s * (1 - step) / 60.0, STRONGEST * s * (1 + step) / 60.0
            s = rpm[i] = peak(f, p[:, i], lo, hi) / STRONGEST * 60.0
    return smoothed_angle(t, rpm)


def speed_error(run, angle):
    """Rms and largest relative speed error over the part of the angle's span where 150 ≤ true rpm ≤ 950."""
    t = np.linspace(*angle.span, 5000)
    true = np.interp(t, run.t, run.rpm)
    keep = (true >= 150) & (true <= 950)
    err = angle.rpm(t[keep]) / true[keep] - 1
    return np.sqrt(np.mean(err**2)), np.abs(err).max(), true[keep].min()


def amplitude_error(run, angle, tacho):
    """Median and 95th percentile of |Δ| [dB] of the 1-rev order functions of 4·gmf + c, 5·gmf − c and 7·gmf + c
    (both channels, 150–950 rpm) against the tacho-based ones."""
    x = np.vstack([run.channels[c] for c in CHANNELS])
    out = []
    for order in (4 * GMF + CARRIER, STRONGEST, 7 * GMF + CARRIER):
        ref = gearoma.order_function(x, run.fs, tacho, order, revs_per_block=1.0, channels=CHANNELS)
        got = gearoma.order_function(x, run.fs, angle, order, revs_per_block=1.0, channels=CHANNELS)
        keep = (ref.rpm > 150) & (ref.rpm < 950) & (ref.time > got.time[0]) & (ref.time < got.time[-1])
        for c in range(len(CHANNELS)):
            amp = np.interp(ref.time[keep], got.time, np.abs(got.values[c]))
            out.append(np.abs(20 * np.log10(amp / np.abs(ref.values[c, keep]))))
    db = np.concatenate(out)
    return np.median(db), np.percentile(db, 95)


def obma_shift(run):
    """Relative difference of each tacho-based mode (300–1100 Hz) to the nearest tacholess one."""
    rec = run.to_recording(list(CHANNELS))
    with_tacho = gearoma.analyze(rec, band=(300.0, 1100.0))
    orders = [p.order for p in with_tacho.orders]
    without = gearoma.analyze(
        rec.select(list(CHANNELS)),
        band=(300.0, 1100.0),
        orders=orders,
        tacholess=GMF,
        rpm_range=RPM_RANGE,
        sidebands=(CARRIER,),
    )
    f_t, f_v = with_tacho.modes.freq_hz, without.modes.freq_hz
    return {float(f): float(f_v[np.argmin(np.abs(f_v - f))] / f - 1) for f in f_t}


def run(h):
    loads = [load_average()]
    for start in (0.0, 100.0):
        r = simulate(start, SEEDS[0])
        x = np.vstack([r.channels[c] for c in CHANNELS])
        tacho = gearoma.ShaftAngle.from_tacho(r.tacho, r.fs)
        case = f"{start:.0f}→1000 rpm"

        def ours(x=x, fs=r.fs):
            return gearoma.ShaftAngle.from_vibration(x, fs, order=None, bench=BENCH, rpm_range=RPM_RANGE)

        ridge = ours()
        frame = ridge.ridge.frame

        def ref(x=x, fs=r.fs, frame=frame):
            return reference_angle(x, fs, frame)

        rpm0 = float(np.interp(GIVEN_AT, r.t, r.rpm))

        def followed(x=x, fs=r.fs, frame=frame, rpm0=rpm0):
            return followed_angle(x, fs, frame, GIVEN_AT, rpm0)

        h.time(case, REFERENCE, ref, repeat=3, min_time=0.0)
        h.time(case, FOLLOWED, followed, repeat=3, min_time=0.0)
        for threads in (1, 2):
            gearoma.set_num_threads(threads)
            h.time(
                case,
                f"gearoma from_vibration, {threads} thread{'s' if threads > 1 else ''}",
                ours,
                repeat=3,
                min_time=0.0,
                baseline=REFERENCE,
            )
        gearoma.set_num_threads(0)
        loads.append(load_average())
        for label, angle in (("gearoma", ridge), (REFERENCE, ref()), (FOLLOWED, followed())):
            rms, worst, low = speed_error(r, angle)
            med, p95 = amplitude_error(r, angle, tacho)
            h.note(
                f"{case}, {label}: speed error {100 * rms:.3f} % rms, {100 * worst:.2f} % at most over "
                f"{low:.0f}–950 rpm; order amplitude vs the tacho-based one: median {med:.3f} dB, "
                f"95 % within {p95:.2f} dB"
            )
    shifts: dict[str, list[float]] = {"646": [], "810": []}
    for start in (0.0, 100.0):
        for seed in SEEDS:
            for f, d in obma_shift(simulate(start, seed)).items():
                for key in shifts:
                    if abs(f / float(key) - 1) < 0.02:
                        shifts[key].append(d)
    loads.append(load_average())
    for key, d in shifts.items():
        a = 100 * np.abs(np.array(d))
        h.note(
            f"OBMA, tacholess vs tacho-based (orders from detect_orders on the tacho analysis; {len(SEEDS)} seeds × "
            f"2 profiles): the {key} Hz mode differs by {', '.join(f'{v:.2f}' for v in sorted(a))} %"
        )
    h.note(
        f"reference: scipy.signal.stft with gearoma's frame ({1e3 * frame:.0f} ms, hop a quarter, zero-padded "
        "twice), the highest bin of 5·gmf − c within the speed range, parabolic refinement, Savitzky–Golay "
        "(9 frames, 2nd order); the followed one searches ±3 % of the previous frame's speed from the true speed "
        "at 5 s (the point rpmtrack asks for); gearoma: the mesh family l·gmf ± c jointly, no point given "
        "(docs/algorithms.md §4), demodulated; 2 threads gain nothing on the loaded machine"
    )
    h.note("1-minute load average of the 2 shared cores (start, after each case, end): " + ", ".join(loads))
