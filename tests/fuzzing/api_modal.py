"""Strategy-table entries of modal analysis: mac, lsfd, plscf, lsce, obma, Stabilization, ModalResult,
refine_poles, Refinement, SweepRateWarning."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
from hypothesis import strategies as st

import gearoma
from gearoma import _core

from .cases import Modal, modal, rotating_force_functions
from .core import Array, Bad, Entry, Flag, Int, Option, Pair, Real, calls

FRF = Array(ndim=(2, 3), complex_ok=True)
FREQ = Array()
CONSTRAINT = Option(_core.OPTIONS["constraint"])
TOLERANCE = Real(0.0)


def check_diagram(s: gearoma.Stabilization) -> None:
    assert np.all(np.diff(s.orders) == 1)
    for n in s.orders:
        p = s.poles(n)
        assert np.all(p.real < 0) and np.all(p.imag > 0), f"order {n}: a pole outside the open upper-left quadrant"
        assert np.all(np.diff(np.abs(p)) >= 0), f"order {n}: poles not by ascending frequency"
        assert s.shapes(n).shape[1] in (0, p.size) and s.participation(n).shape[1] == p.size


def check_modes(m: gearoma.ModalResult) -> None:
    n = len(m)
    assert m.damping.shape == m.spread_freq_hz.shape == m.cluster_size.shape == (n,)
    assert np.all(np.diff(m.freq_hz) >= 0) and np.all(m.freq_hz > 0)
    assert m.shapes.shape[1] == n or n == 0
    assert m.table().count("\n") == n


# --- mac --------------------------------------------------------------------------------------------------------


@st.composite
def mac_args(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n_dof = draw(st.integers(1, 8))

    def vectors():
        shape = (n_dof,) if draw(st.booleans()) else (n_dof, draw(st.integers(1, 5)))
        v = rng.standard_normal(shape) + (1j * rng.standard_normal(shape) if draw(st.booleans()) else 0.0)
        return v

    args = {"a": vectors()}
    if draw(st.booleans()):
        args["b"] = vectors()
    return args


def check_mac(m) -> None:
    m = np.asarray(m)
    assert np.all((m >= 0) & (m <= 1 + 1e-12)), "MAC outside [0, 1]"


# --- lsfd, plscf, lsce ------------------------------------------------------------------------------------------


def frf_of(m: Modal, draw):
    """The FRFs as (n_out, n_ref, n) or, for one reference, sometimes as (n_out, n)."""
    return m.frf[:, 0, :] if m.frf.shape[1] == 1 and draw(st.booleans()) else m.frf


@st.composite
def lsfd_args(draw):
    m = draw(modal())
    args = {"freq_hz": m.freq_hz, "frf": frf_of(m, draw), "poles": m.poles}
    if draw(st.booleans()):
        args["residuals"] = draw(st.booleans())
    if draw(st.booleans()):
        args["conjugate"] = draw(st.sampled_from(_core.OPTIONS["conjugate"]))
    if draw(st.booleans()):
        args["weights"] = np.random.default_rng(1).uniform(0.5, 1.0, m.freq_hz.size)
    h = m.frf

    def check(fit):
        # The data are an exact sum of the modes (plus 1e-6 noise): the fit with the true poles reproduces them, to
        # the data's scale c (1, or the factor an edge call scaled frf by: the fit is linear in the data).
        s = fit.synthesize(m.freq_hz)
        c = np.vdot(h, s) / np.vdot(h, h)
        assert any(abs(c / k - 1) < 1e-3 for k in (1.0, 1e-300, 1e150)), f"LSFD gives the data times {c:.3g}"
        err = np.abs(s - c * h).max() / np.abs(c * h).max()
        assert err < 1e-3, f"LSFD with the true poles leaves a relative misfit {err:.2e}"

    args["_check"] = check
    return args


@st.composite
def duplicate_poles(draw):
    m = draw(modal(max_modes=2))
    return gearoma.lsfd, (m.freq_hz, m.frf, np.concatenate([m.poles, m.poles[:1]])), {}, ("poles",)


@st.composite
def plscf_args(draw):
    m = draw(modal())
    lo = draw(st.integers(1, 4))
    args = {"freq_hz": m.freq_hz, "frf": frf_of(m, draw), "max_order": draw(st.integers(lo, 16))}
    if lo > 1 or draw(st.booleans()):
        args["min_order"] = lo
    if draw(st.booleans()):
        a, b = m.freq_hz[0], m.freq_hz[-1]
        w = b - a
        args["band"] = (a + draw(st.floats(0.0, 0.3)) * w, b - draw(st.floats(0.0, 0.3)) * w)
    if draw(st.booleans()):
        args["constraint"] = draw(st.sampled_from(_core.OPTIONS["constraint"]))
    if draw(st.booleans()):
        n_out = m.frf.shape[0]
        shape = (m.freq_hz.size,) if draw(st.booleans()) else (n_out, m.freq_hz.size)
        args["weights"] = np.random.default_rng(2).uniform(0.1, 1.0, shape)
    return args


@st.composite
def band_outside(draw):
    m = draw(modal())
    f0, f1 = m.freq_hz[0], m.freq_hz[-1]
    band = draw(st.sampled_from([(f1 + 1.0, f1 + 10.0), (0.0, f0 * 0.5), (f0 - 100.0, f0 - 50.0)]))
    return gearoma.plscf, (m.freq_hz, m.frf), {"max_order": 4, "band": band}, ("band",)


@st.composite
def lsce_args(draw):
    m = draw(modal())
    args = {"freq_hz": m.freq_hz, "frf": frf_of(m, draw), "max_order": draw(st.integers(1, 12))}
    if draw(st.booleans()):
        args["min_order"] = draw(st.integers(1, args["max_order"]))
    if draw(st.booleans()):
        args["skip"] = draw(st.integers(0, 3))
    return args


MODAL_KINDS = {"freq_hz": FREQ, "frf": FRF, "max_order": Int(1), "min_order": Int(1)}

LSFD = (
    Entry(
        "lsfd",
        gearoma.lsfd,
        lsfd_args(),
        {
            "freq_hz": FREQ,
            "frf": FRF,
            "poles": Bad((np.array([-1.0 - 5j]), np.array([1.0 + 5j]), np.array([np.nan + 1j]), "ab", None, [[1j]])),
            "residuals": Flag(),
            "conjugate": Option(_core.OPTIONS["conjugate"]),
            "weights": Array(optional=True),
        },
        positional=("freq_hz", "frf", "poles"),
        extra_invalid=(calls(duplicate_poles(), "lsfd"),),
    ),
)

PLSCF = (
    Entry(
        "plscf",
        gearoma.plscf,
        plscf_args(),
        {
            **MODAL_KINDS,
            "band": Pair(lo=0.0, optional=True),
            "constraint": CONSTRAINT,
            "weights": Array(ndim=(1, 2), optional=True),
        },
        positional=("freq_hz", "frf"),
        extra_invalid=(calls(band_outside(), "plscf"),),
        check=check_diagram,
    ),
)

LSCE = (
    Entry(
        "lsce",
        gearoma.lsce,
        lsce_args(),
        {**MODAL_KINDS, "skip": Int(0), "n_samples": Int(0)},
        positional=("freq_hz", "frf"),
        check=check_diagram,
    ),
)

MAC = (
    Entry(
        "mac",
        gearoma.mac,
        mac_args(),
        {"a": Array(ndim=(1, 2), complex_ok=True), "b": Array(ndim=(1, 2), complex_ok=True, optional=True)},
        positional=("a",),
        aliases={"b": ("a",)},
        check=check_mac,
    ),
)


# --- obma -------------------------------------------------------------------------------------------------------


@st.composite
def obma_args(draw):
    m = draw(modal(max_ref=2))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    ofs = rotating_force_functions(m, draw(st.integers(1, 3)), rng)
    args = {"order_functions": ofs[0] if len(ofs) == 1 and draw(st.booleans()) else ofs}
    args["max_order"] = draw(st.integers(2, 14))
    f0, f1 = m.freq_hz[0], m.freq_hz[-1]
    if draw(st.booleans()):
        args["band"] = (f0 + 0.1 * (f1 - f0), f1)
    if draw(st.booleans()):
        args["compensate"] = draw(st.booleans())
    if draw(st.booleans()):
        args["cap_hz"] = draw(st.floats(0.5 * f0, f1))
    if draw(st.booleans()):
        args["mask_ends"] = draw(st.floats(0.0, 0.2))
    if draw(st.booleans()):
        c = draw(st.floats(f0, f1))
        args["mask_hz"] = [(c, c + 0.02 * (f1 - f0))]
    if draw(st.booleans()):
        args["constraint"] = draw(st.sampled_from(_core.OPTIONS["constraint"]))
    if draw(st.booleans()):
        args["tol_mac"] = draw(st.floats(0.01, 0.2))
    return args


def check_obma(out) -> None:
    diagram, modes = out
    check_diagram(diagram)
    check_modes(modes)


# NaN where a figure is unknown (documented on ModalResult): the sweep rate of FRF modes or of order functions
# without times, and the noise standard deviations of LSCE modes.
MODAL_NAN = ("*.sweep_rate", "*.min_duration_s", "*.freq_std", "*.damping_std")

OBMA = (
    Entry(
        "obma",
        gearoma.obma,
        obma_args(),
        {
            "order_functions": Bad((None, [], "ab", 3.0, [None], [object()], {"a": 1})),
            "max_order": Int(1),
            "min_order": Int(1),
            "band": Pair(lo=0.0, optional=True),
            "compensate": Flag(),
            "cap_hz": Real(0.0, optional=True),
            "mask_ends": Real(0.0, 0.5, lo_closed=True),
            "mask_hz": Bad(([(np.nan, 1.0)], [(50.0, 10.0)], [(1.0,)], "ab", [5.0], [(1.0, np.inf)], None)),
            "constraint": CONSTRAINT,
            "tol_mac": TOLERANCE,
            "freqs": Bad(([], [-1.0], [np.nan], "ab", [[1.0]])),
        },
        positional=("order_functions",),
        check=check_obma,
        nan_ok=MODAL_NAN,
        cost=2.0,
    ),
)


# --- Stabilization, ModalResult ---------------------------------------------------------------------------------


@st.composite
def diagram_methods(draw):
    args = {k: v for k, v in draw(plscf_args()).items() if not k.startswith("_")}
    s = gearoma.plscf(**args)
    what = draw(st.sampled_from(["select", "labels", "poles", "freq_hz", "damping", "shapes", "participation"]))
    out = {"diagram": s, "what": what}
    if what in ("select", "labels"):
        for name, lo, hi in (("tol_freq", 0.001, 0.05), ("tol_damping", 0.01, 0.3), ("tol_mac", 0.001, 0.1)):
            if draw(st.booleans()):
                out[name] = draw(st.floats(lo, hi))
        if draw(st.booleans()):
            out["levels"] = draw(st.integers(1, 3))
    if what == "select":
        if draw(st.booleans()):
            out["min_fraction"] = draw(st.floats(0.05, 1.0))
    elif what != "labels":
        out["order"] = int(draw(st.sampled_from(list(s.orders))))
    return out


def diagram_method(diagram, what, **kw):
    return getattr(diagram, what)(**kw)


STABILIZATION = (
    Entry(
        "Stabilization",
        diagram_method,
        diagram_methods(),
        {
            "order": Bad((0, -1, 10**6, 2**63, 1.5, "3", None)),
            "tol_freq": TOLERANCE,
            "tol_damping": TOLERANCE,
            "tol_mac": TOLERANCE,
            "levels": Int(1),
            "min_fraction": Real(0.0, 1.0, hi_closed=True),
        },
        positional=("diagram", "what"),
        nan_ok=MODAL_NAN,
    ),
)


@st.composite
def modal_result_args(draw):
    args = {k: v for k, v in draw(obma_args()).items() if not k.startswith("_")}
    return {"modes": gearoma.obma(**args)[1]}


def modal_result_views(modes):
    return modes.poles, modes.spread, modes.table(), repr(modes), len(modes)


MODAL_RESULT = (Entry("ModalResult", modal_result_views, modal_result_args(), positional=("modes",), cost=2.0),)

# --- refine_poles, Refinement -----------------------------------------------------------------------------------


@st.composite
def refine_args(draw):
    """The exact modal data (1e-6 noise) and its true poles moved by up to 0.2 % in frequency and 10 % in damping:
    the refinement comes back to the truth."""
    m = draw(modal())
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    start = m.poles.real * rng.uniform(0.9, 1.1, m.poles.size) + 1j * m.poles.imag * rng.uniform(
        0.998, 1.002, m.poles.size
    )
    args = {"data": [(m.freq_hz, frf_of(m, draw))], "poles": start}
    if draw(st.booleans()):
        args["residuals"] = draw(st.booleans())
    if draw(st.booleans()):
        args["max_iter"] = draw(st.integers(20, 200))
    truth = m.poles

    def check(r: gearoma.Refinement) -> None:
        assert r.poles.shape == r.freq_std.shape == r.damping_std.shape == truth.shape
        assert r.cov.shape == (2 * truth.size, 2 * truth.size)
        assert r.cost <= r.cost_start * (1 + 1e-9), "the refinement raised the residual"
        if r.converged:
            err = np.abs(r.poles - truth) / np.abs(truth)
            assert np.all(err < 1e-3), f"refined poles off the truth by {err.max():.2e}"

    args["_check"] = check
    return args


REFINE_KINDS = {
    "data": Bad(([], None, [(np.arange(3.0), np.ones(3))], [(np.arange(10.0)[::-1], np.ones((1, 10)))], "ab")),
    "poles": Bad((np.array([]), np.array([1.0 + 5j]), np.array([np.nan + 1j]), "ab", None, [[1j]])),
    "conjugate": Option(_core.OPTIONS["conjugate"]),
    "residuals": Flag(),
    "max_iter": Int(1),
}

REFINE_POLES = (
    Entry("refine_poles", gearoma.refine_poles, refine_args(), REFINE_KINDS, positional=("data", "poles"), cost=2.0),
)


def refinement_views(refinement: gearoma.Refinement):
    return refinement.freq_hz, refinement.damping, refinement.cov, refinement.converged


@st.composite
def refinement_args(draw):
    args = {k: v for k, v in draw(refine_args()).items() if not k.startswith("_")}
    return {"refinement": gearoma.refine_poles(**args)}


REFINEMENT = (Entry("Refinement", refinement_views, refinement_args(), positional=("refinement",), cost=2.0),)

# --- SweepRateWarning -------------------------------------------------------------------------------------------


@st.composite
def sweep_args(draw):
    """Order functions of a few damped modes whose run-up lasts `duration` s (0.01 s: far too fast for the
    lightest damping; 1000 s: quasi-stationary)."""
    m = draw(modal(max_ref=2))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    ofs = rotating_force_functions(m, draw(st.integers(1, 2)), rng)
    duration = draw(st.sampled_from([0.01, 0.1, 1.0, 10.0, 1000.0]))
    ofs = [dataclasses.replace(of, time=of.time * duration) for of in ofs]
    return {"order_functions": ofs, "max_order": draw(st.integers(4, 12))}


def sweep_rate_warning(order_functions, max_order):
    """obma warns with a SweepRateWarning (a UserWarning) exactly when a mode it returns has η > 0.1, and the
    warning names each such mode's frequency."""
    assert issubclass(gearoma.SweepRateWarning, UserWarning)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _, modes = gearoma.obma(order_functions, max_order=max_order)
    sweep = [w for w in caught if issubclass(w.category, gearoma.SweepRateWarning)]
    fast = modes.freq_hz[modes.sweep_rate > 0.1]
    assert len(sweep) == (1 if fast.size else 0), (len(sweep), modes.sweep_rate)
    if fast.size:
        text = str(sweep[0].message)
        assert all(f"{f:.1f} Hz" in text for f in fast), text
    return modes


SWEEP_RATE_WARNING = (
    Entry("SweepRateWarning", sweep_rate_warning, sweep_args(), nan_ok=MODAL_NAN, check=check_modes, cost=3.0),
)

ENTRIES = {
    "SweepRateWarning": SWEEP_RATE_WARNING,
    "mac": MAC,
    "lsfd": LSFD,
    "plscf": PLSCF,
    "lsce": LSCE,
    "obma": OBMA,
    "Stabilization": STABILIZATION,
    "ModalResult": MODAL_RESULT,
    "refine_poles": REFINE_POLES,
    "Refinement": REFINEMENT,
}
