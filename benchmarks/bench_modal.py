"""pLSCF stabilization diagram: gearoma vs its NumPy reference and the peers (sdypy-EMA LSCF, pyOMA2 pLSCF,
strid PolyReferenceLSCF), on one synthetic case: 9 modes 58–575 Hz, 2001 lines 0–1000 Hz, 6 outputs ×
2 references, accelerance, 2 % relative noise, model orders 1…60 (sdypy: its single-reference LSCF with
pol_order_high = 60, i.e. scalar degrees 2…120, the same number of poles). A second case fits the band
100–500 Hz of the same data (gearoma, its NumPy reference and sdypy: the other peers take no band)."""

import sys
import warnings
from pathlib import Path

import numpy as np

import gearoma

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from harness import load_average
from plscf_numpy import plscf_numpy
from synthetic_frf import add_noise, frf_case

NAME = "Modal: pLSCF stabilization diagram (2001 lines, 6 × 2 FRFs, orders 1–60, 2 % noise)"
ORDER = 60
BAND = (100.0, 500.0)
REFERENCE = "NumPy reference (same algorithm)"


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


def sdypy_peer(frf, f, band):
    from sdypy import EMA

    def run():
        m = EMA.Model(
            frf.reshape(-1, f.size), f, lower=band[0], upper=band[1], pol_order_high=ORDER, frf_form="accelerance"
        )
        m.get_poles(show_progress=False)
        return m

    return run, lambda m: m.all_poles[-1]


def strid_peer(frf, f):
    import strid

    def run():
        est = strid.PolyReferenceLSCF(frf, 2 * f[-1])
        out = []
        for n in range(1, ORDER + 1):
            _, d = est.perform(n, ORDER)
            ev = np.linalg.eigvals(strid._fdid.find_companion_matrix(d))
            out.append(np.log(ev[np.abs(ev) > 0]) * 2 * f[-1])
        return out

    return run, lambda out: out[-1]


def pyoma2_peer(frf, f):
    from pyoma2.functions import plscf as pyoma_plscf

    dt = 1 / (2 * f[-1])

    def run():
        # sgn_basf=+1 (its "HI" basis, α_n = I): with the default −1 the basis is e^{−jωΔt}, the FRF's poles
        # come out with Re λ > 0, and pLSCF_poles replaces every such pole by NaN (2 of 62 poles left at order
        # 30, none of them physical: the 1624 % of the first run).
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ad, bn = pyoma_plscf.pLSCF(frf, dt, ORDER, sgn_basf=1)
            return pyoma_plscf.pLSCF_poles(ad, bn, dt, "per", 0)

    def poles_of(out):
        lam = out[3][:, -1]  # (pole, order) table of λ, NaN-padded: the last column is order ORDER
        return lam[np.isfinite(lam)]

    return run, poles_of


def run(h):
    f, frf, model = frf_case()
    frf = add_noise(frf, 0.02)
    inside = (model.freq_hz > BAND[0]) & (model.freq_hz < BAND[1])
    k = (f >= BAND[0]) & (f <= BAND[1])
    cases = {
        "diagram, orders 1–60": dict(band=None, truth=model.poles, ref_data=(f, frf), sdypy_band=(0.5, f[-1])),
        "band 100–500 Hz, orders 1–60": dict(
            band=BAND, truth=model.poles[inside], ref_data=(f[k], frf[..., k]), sdypy_band=BAND
        ),
    }
    loads = [load_average()]
    for case, c in cases.items():
        results = {}

        def ours(band=c["band"]):
            return gearoma.plscf(f, frf, max_order=ORDER, band=band)

        def ref(data=c["ref_data"]):
            return plscf_numpy(*data, ORDER)

        results[REFERENCE] = (ref, lambda out: out[ORDER])
        h.time(case, REFERENCE, ref, repeat=3, min_time=0.0)
        for threads in (1, 2):
            gearoma.set_num_threads(threads)
            name = f"gearoma, {threads} thread{'s' if threads > 1 else ''}"
            h.time(case, name, ours, baseline=REFERENCE)
            results[name] = (ours, lambda st: st.poles(ORDER))
        gearoma.set_num_threads(0)
        loads.append(load_average())

        peers = []
        for label, make in (
            ("sdypy-EMA LSCF", lambda c=c: sdypy_peer(frf, f, c["sdypy_band"])),
            ("strid PolyReferenceLSCF", lambda: strid_peer(frf, f)),
            ("pyOMA2 pLSCF", lambda: pyoma2_peer(frf, f)),
        ):
            if c["band"] is not None and label != "sdypy-EMA LSCF":
                continue  # no band option
            try:
                fn, poles_of = make()
            except ImportError as exc:
                h.note(f"{label} not installed ({exc})")
                continue
            peers.append((label, fn, poles_of, 3 if label.startswith("sdypy") else 1))

        for name, fn, poles_of, repeat in peers:
            try:
                h.time(case, name, fn, repeat=repeat, min_time=0.0)
            except Exception as exc:  # a peer that cannot be driven on this case is reported, not invented
                h.note(f"{name}: failed on {case} ({type(exc).__name__}: {exc})")
                continue
            results[name] = (fn, poles_of)
        others = [x for x in h.rows if x.case == case and not x.impl.startswith("gearoma")]
        for r in h.rows:
            if r.case == case and r.impl.startswith("gearoma"):
                r.baseline = min(others, key=lambda x: x.median_s).impl

        for name, (fn, poles_of) in results.items():
            h.peak_memory(case, name, fn)
            ef, ez = accuracy(poles_of(fn()), c["truth"])
            for r in h.rows:
                if r.case == case and r.impl == name:
                    r.extra = f"order {ORDER}: max freq err {100 * ef:.3f} %, max damping err {100 * ez:.2f} %"

        sel = ours().select()
        want = inside if c["band"] else np.ones(model.freq_hz.size, bool)
        ok = len(sel) == want.sum()
        ef = np.max(np.abs(sel.freq_hz / model.freq_hz[want] - 1)) if ok else np.nan
        ez = np.max(np.abs(sel.damping / model.damping[want] - 1)) if ok else np.nan
        h.note(
            f"{case}: gearoma automatic selection: {len(sel)} modes (truth {want.sum()}), max freq err "
            f"{100 * ef:.3f} %, max damping err {100 * ez:.2f} % (cluster medians over orders)"
        )
    h.note(
        f"1-minute load average of the 2 shared cores at the start, after each case's gearoma timings and at the "
        f"end: {', '.join([*loads, load_average()])}."
    )
    h.note(
        "gearoma's order-60 column in the band: its highest orders there are noisy, the monomials z^0…z^60 being "
        "ill-conditioned on the 46 % of the circle that 100–500 Hz covers (the NumPy reference truncates R's "
        "eigenvalues below 1e-14 of the largest, which regularises); the stable clusters of the selection are not."
    )
    h.note("Accuracy columns: pole nearest each true mode at order 60, |Re λ| used so a mirrored pole counts.")
    h.note(
        "Ratios of gearoma are against the fastest other implementation. Peak MB is tracemalloc's: Python "
        "allocations only, so gearoma's Rust work buffers are not counted."
    )
    h.note(
        "sdypy-EMA in the band: its lower limit zeroes the lines below 100 Hz and keeps Δt = 1/(2·500 Hz); its "
        "normal equations are then nearly singular (its poles are off by 0.2–0.8 % even on clean band data)."
    )
