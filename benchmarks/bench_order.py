"""Order tracking: tacho → angle → order function, and Vold–Kalman, against a NumPy/SciPy reference of the same
steps (order_reference.py) and against rota-order, on the synthetic run-up of tests/synthetic_runup.py
(10 s at 25.6 kHz, 100 → 1000 rpm, 1/rev tacho, orders 1, 2, 4.5, 23 through a 200 Hz ζ = 5 % mode, 46, 160)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

import gearoma

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
sys.path.insert(0, str(HERE))

import order_reference  # noqa: E402
from harness import Row  # noqa: E402
from synthetic_runup import make_runup  # noqa: E402

NAME = "Order tracking (10 s at 25.6 kHz run-up, 100 → 1000 rpm)"
SPR = 512
VK_ORDERS = [1.0, 2.0, 4.5, 23.0, 46.0, 160.0]
VK_BANDWIDTH_HZ = 5.0

try:
    import rota
    import rota.extract
    import rota.maps
    import rota.slices
    import rota.speed
except ImportError:  # benchmark-only peer: pip install -r benchmarks/requirements.txt
    rota = None


def accuracy(run, order, time, rpm, values, phase_shift=0.0):
    """Median |dB| and |deg| against the analytic truth over 150–950 rpm (phase_shift: turns of the peer's zero)."""
    truth = run.truth(order, time) * np.exp(2j * np.pi * order * phase_shift)
    sel = (rpm > 150) & (rpm < 950) & np.isfinite(values)
    ratio = values[sel] / truth[sel]
    return np.median(np.abs(20 * np.log10(np.abs(ratio)))), np.median(np.abs(np.degrees(np.angle(ratio))))


def ours(run, order, method="cot"):
    angle = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs)
    of = gearoma.order_function(run.x, run.fs, angle, order, samples_per_rev=SPR, method=method)
    return of.time, of.rpm, of.values[0]


def reference(run, order):
    return order_reference.order_function(run.x, run.tacho, run.fs, order, samples_per_rev=SPR)


def peer(run, order):
    rpm = rota.speed.tacho_to_rpm(run.tacho, run.fs)
    m = rota.maps.rpm_order_map(run.x, run.fs, rpm, order_resolution=0.25, samples_per_rev=SPR, amplitude="peak")
    s = rota.slices.order_slice(m, order)
    return s.t, s.rpm, s.complex


CHILD = r"""
import json, sys, time
sys.path.insert(0, {tests!r}); sys.path.insert(0, {bench!r})
import numpy as np
from synthetic_runup import make_runup
import gearoma
run = make_runup()
impl = {impl!r}
if impl.startswith("gearoma"):
    gearoma.set_num_threads({threads})
    angle = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs)
    call = lambda: gearoma.vold_kalman(run.x, run.fs, angle, {orders}, bandwidth_hz={bw})
else:
    import rota.extract, rota.speed
    rpm = rota.speed.tacho_to_rpm(run.tacho, run.fs)
    call = lambda: rota.extract.order_waveform(run.x, run.fs, rpm, {orders}, bandwidth={bw}).envelopes.T
def status(key):
    return next(int(l.split()[1]) for l in open("/proc/self/status") if l.startswith(key + ":"))
# Reset the peak-RSS mark to the current RSS (Linux clear_refs), so the peak below is this call's alone.
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")
before = status("VmRSS")
t0 = time.perf_counter()
env = call()
dt = time.perf_counter() - t0
peak = status("VmHWM")
sel = (run.rpm(run.t) > 300) & (run.rpm(run.t) < 900)
k = {orders}.index(23.0)
shift = 0.0 if impl.startswith("gearoma") else run.theta0
truth = run.truth(23.0, run.t[sel]) * np.exp(2j * np.pi * 23.0 * shift)
ratio = env[k, sel] / truth
print(json.dumps(dict(seconds=dt, peak_mb=(peak - before) / 1024,
                      db=float(np.median(np.abs(20 * np.log10(np.abs(ratio))))),
                      deg=float(np.median(np.abs(np.degrees(np.angle(ratio))))))))
"""


def child(impl, threads=0):
    """One Vold–Kalman call in a fresh process: wall time, peak RSS above the RSS before the call (kB counted by
    the kernel, so Rust allocations count), accuracy."""
    code = CHILD.format(
        tests=str(HERE.parent / "tests"),
        bench=str(HERE),
        impl=impl,
        threads=threads,
        orders=VK_ORDERS,
        bw=VK_BANDWIDTH_HZ,
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def run(h):
    data = make_runup()
    case = "tacho → angle → order function (order 23)"
    h.time(case, "NumPy/SciPy reference", lambda: reference(data, 23.0), repeat=5)
    fastest = None
    for threads in (1, 2):
        gearoma.set_num_threads(threads)
        fastest = h.time(
            case,
            f"gearoma COT, {threads} thread{'s' if threads > 1 else ''}",
            lambda: ours(data, 23.0),
            baseline="NumPy/SciPy reference",
        )
    h.time(
        case,
        "gearoma TVDFT (no resampling), 2 threads",
        lambda: ours(data, 23.0, "tvdft"),
        baseline="NumPy/SciPy reference",
    )
    gearoma.set_num_threads(0)
    if rota is not None:
        t_peer = h.time(
            case,
            f"rota-order {rota.__version__} (tacho_to_rpm, rpm_order_map, order_slice)",
            lambda: peer(data, 23.0),
            repeat=3,
        )
        h.rows[-1].extra = f"gearoma COT (2 threads) is {t_peer / fastest:.1f}× faster"

    impls = [
        ("gearoma COT", lambda o: ours(data, o), 0.0),
        ("gearoma TVDFT", lambda o: ours(data, o, "tvdft"), 0.0),
        ("NumPy/SciPy reference", lambda o: reference(data, o), 0.0),
    ]
    if rota is not None:
        impls.append(("rota-order", lambda o: peer(data, o), data.theta0))
    for order in (23.0, 160.0):
        parts = []
        for label, fn, shift in impls:
            db, deg = accuracy(data, order, *fn(order), phase_shift=shift)
            parts.append(f"{label} {db:.3f} dB / {deg:.2f}°")
        h.note(f"order {order:g}, median |error| over 150–950 rpm vs the analytic truth: " + "; ".join(parts))
    if rota is not None:
        h.note(
            "rota-order derives the angle by integrating its smoothed tacho speed (rpm_to_phase) and reads the "
            "map line nearest the order; its phase is referenced to t = 0, shifted here to the tacho zero."
        )

    vk_case = f"Vold–Kalman, 256 k samples, {len(VK_ORDERS)} orders, {VK_BANDWIDTH_HZ:g} Hz"
    results = {"gearoma, 1 thread": child("gearoma", 1), "gearoma, 2 threads": child("gearoma", 2)}
    peer_name = None
    if rota is not None:
        peer_name = f"rota-order {rota.__version__} order_waveform"
        results[peer_name] = child("rota")
    for impl, r in results.items():
        h.rows.append(
            Row(
                vk_case,
                impl,
                r["seconds"],
                1,
                None,
                r["peak_mb"],
                f"order 23: {r['db']:.3f} dB / {r['deg']:.2f}° median error, 300–900 rpm",
            )
        )
    if peer_name is not None:
        g, p = results["gearoma, 2 threads"], results[peer_name]
        h.note(
            f"Vold–Kalman: gearoma (2 threads) is {p['seconds'] / g['seconds']:.1f}× faster than rota-order and "
            f"uses {p['peak_mb'] / g['peak_mb']:.0f}× less memory (one call each in a fresh process; peak MB is "
            "the peak RSS during the call above the RSS before it, so Rust allocations count; the output "
            f"envelopes alone are {len(VK_ORDERS) * data.x.size * 16 / 2**20:.1f} MB)."
        )
    h.note(
        f"gearoma's Vold–Kalman carries the envelopes on nodes every {int(data.fs / (20 * VK_BANDWIDTH_HZ))} "
        "samples (20 per 1/bandwidth, the default); decimation=1 is the sample-rate filter."
    )
