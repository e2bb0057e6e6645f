"""pLSCF stabilization diagram: gearoma vs its NumPy reference and the peers (sdypy-EMA LSCF, pyOMA2 pLSCF,
strid PolyReferenceLSCF), on one synthetic case: 9 modes 58–575 Hz, 2001 lines 0–1000 Hz, 6 outputs ×
2 references, accelerance, 2 % relative noise, model orders 1…60 (sdypy: its single-reference LSCF with
pol_order_high = 60, i.e. scalar degrees 2…120, the same number of poles)."""

import sys
import warnings
from pathlib import Path

import numpy as np

import gearoma

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from plscf_numpy import plscf_numpy  # noqa: E402
from synthetic_frf import add_noise, frf_case  # noqa: E402

NAME = "Modal: pLSCF stabilization diagram (2001 lines, 6 × 2 FRFs, orders 1–60, 2 % noise)"
ORDER = 60


def accuracy(poles, truth):
    """Max relative error of frequency and damping of the pole nearest each true mode (sign-agnostic)."""
    p = np.asarray(poles)
    p = p[np.isfinite(p) & (np.abs(p) > 0)]
    ef, ez = [], []
    for t in truth:
        i = np.argmin(np.abs(np.abs(p) - abs(t)) + 0.1 * np.abs(np.abs(p.real) - abs(t.real)))
        ef.append(abs(abs(p[i]) / abs(t) - 1))
        ez.append(abs((abs(p[i].real) / abs(p[i])) / (-t.real / abs(t)) - 1))
    return max(ef), max(ez)


def run(h):
    f, frf, model = frf_case()
    frf = add_noise(frf, 0.02)
    truth = model.poles
    case = "diagram, orders 1–60"
    results = {}

    def ours():
        return gearoma.plscf(f, frf, max_order=ORDER)

    def ref():
        return plscf_numpy(f, frf, ORDER)

    results["NumPy reference (same algorithm)"] = (ref, lambda out: out[ORDER])
    h.time(case, "NumPy reference (same algorithm)", ref, repeat=3, min_time=0.0)
    for threads in (1, 2):
        gearoma.set_num_threads(threads)
        name = f"gearoma, {threads} thread{'s' if threads > 1 else ''}"
        h.time(case, name, ours, baseline="NumPy reference (same algorithm)")
        results[name] = (ours, lambda st: st.poles(ORDER))
    gearoma.set_num_threads(0)

    peers = []
    try:
        from sdypy import EMA

        def sdypy_lscf():
            m = EMA.Model(frf.reshape(-1, f.size), f, lower=0.5, upper=1000.0, pol_order_high=ORDER,
                          frf_form="accelerance")
            m.get_poles(show_progress=False)
            return m

        peers.append(("sdypy-EMA LSCF", sdypy_lscf, lambda m: m.all_poles[-1], 3))
    except ImportError as exc:
        h.note(f"sdypy-EMA not installed ({exc})")
    try:
        import strid

        def strid_lscf():
            est = strid.PolyReferenceLSCF(frf, 2 * f[-1])
            out = []
            for n in range(1, ORDER + 1):
                _, d = est.perform(n, ORDER)
                ev = np.linalg.eigvals(strid._fdid.find_companion_matrix(d))
                out.append(np.log(ev[np.abs(ev) > 0]) * 2 * f[-1])
            return out

        peers.append(("strid PolyReferenceLSCF", strid_lscf, lambda out: out[-1], 1))
    except ImportError as exc:
        h.note(f"strid not installed ({exc})")
    try:
        from pyoma2.functions import plscf as pyoma_plscf

        def pyoma2_plscf():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ad, bn = pyoma_plscf.pLSCF(frf, 1 / (2 * f[-1]), ORDER, sgn_basf=-1)
                return pyoma_plscf.pLSCF_poles(ad, bn, 1 / (2 * f[-1]), "per", 0)

        def pyoma2_poles(out):
            fn, xi = out[0][:, -1], out[1][:, -1]  # (pole, order) tables, NaN-padded
            w = 2 * np.pi * fn
            return -xi * w + 1j * w * np.sqrt(np.clip(1 - xi**2, 0, None))

        peers.append(("pyOMA2 pLSCF", pyoma2_plscf, pyoma2_poles, 1))
    except ImportError as exc:
        h.note(f"pyOMA2 not installed ({exc})")

    for name, fn, poles_of, repeat in peers:
        try:
            h.time(case, name, fn, repeat=repeat, min_time=0.0)
        except Exception as exc:  # a peer that cannot be driven on this case is reported, not invented
            h.note(f"{name}: failed on this case ({type(exc).__name__}: {exc})")
            continue
        results[name] = (fn, poles_of)
    for r in h.rows:
        if r.case == case and r.impl.startswith("gearoma"):
            r.baseline = min((x for x in h.rows if x.case == case and not x.impl.startswith("gearoma")),
                             key=lambda x: x.median_s).impl

    for name, (fn, poles_of) in results.items():
        h.peak_memory(case, name, fn)
        ef, ez = accuracy(poles_of(fn()), truth)
        for r in h.rows:
            if r.case == case and r.impl == name:
                r.extra = f"order {ORDER}: max freq err {100 * ef:.3f} %, max damping err {100 * ez:.2f} %"

    sel = ours().select()
    ef = np.max(np.abs(sel.freq_hz / model.freq_hz - 1)) if len(sel) == 9 else np.nan
    ez = np.max(np.abs(sel.damping / model.damping - 1)) if len(sel) == 9 else np.nan
    h.note(f"gearoma automatic selection: {len(sel)} modes (truth 9), max freq err {100 * ef:.3f} %, "
           f"max damping err {100 * ez:.2f} % (cluster medians over orders)")
    h.note("Accuracy columns: pole nearest each true mode at order 60, |Re λ| used so a mirrored pole counts.")
    h.note("Ratios of gearoma are against the fastest other implementation. Peak MB is tracemalloc's: Python "
           "allocations only, so gearoma's Rust work buffers are not counted.")
