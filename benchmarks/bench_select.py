"""Stabilization diagram + automatic selection: gearoma's core selection against the diagram alone and against the
NumPy reference of the same selection (the former Python implementation, tests/select_numpy.py), on the modal
benchmark's case (9 modes 58–575 Hz, 2001 lines, 6 outputs × 2 references, 2 % noise, orders 1–60)."""

import sys
from pathlib import Path

import numpy as np

import gearoma

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from harness import load_average
from select_numpy import Reference
from synthetic_frf import add_noise, frf_case

NAME = "Modal: diagram + automatic selection (2001 lines, 6 × 2 FRFs, orders 1–60, 2 % noise)"
ORDER = 60
CASE = "plscf orders 1–60 + select()"
DIAGRAM = "gearoma diagram alone"


def run(h):
    f, frf, model = frf_case()
    frf = add_noise(frf, 0.02)
    loads = [load_average()]
    for threads in (1, 2):
        gearoma.set_num_threads(threads)
        tag = f", {threads} thread{'s' if threads > 1 else ''}"
        base = DIAGRAM + tag
        t_diag = h.time(CASE, base, lambda: gearoma.plscf(f, frf, max_order=ORDER))
        t_sel = h.time(
            CASE,
            "gearoma diagram + core selection" + tag,
            lambda: gearoma.plscf(f, frf, max_order=ORDER).select(uncertainty=False),
            baseline=base,
        )
        t_unc = h.time(
            CASE,
            "gearoma diagram + core selection + σ" + tag,
            lambda: gearoma.plscf(f, frf, max_order=ORDER).select(),
            baseline=base,
        )
        t_ref = h.time(
            CASE,
            "gearoma diagram + NumPy reference selection" + tag,
            lambda: Reference(gearoma.plscf(f, frf, max_order=ORDER)).select(),
            baseline=base,
            repeat=3,
        )
        h.note(
            f"{threads} thread(s): diagram + selection / diagram alone = {t_sel / t_diag:.2f} (with σ and LSFD shapes "
            f"{t_unc / t_diag:.2f}); the NumPy reference selection alone costs {(t_ref - t_diag) * 1e3:.0f} ms, the "
            f"core selection {(t_sel - t_diag) * 1e3:.1f} ms (with shapes) and σ {(t_unc - t_sel) * 1e3:.1f} ms more."
        )
        loads.append(load_average())
    gearoma.set_num_threads(0)
    st = gearoma.plscf(f, frf, max_order=ORDER)
    r = st.select()
    ref = Reference(st).select()
    same = len(r) == ref[0].size and np.allclose(r.freq_hz, ref[0], rtol=1e-12)
    h.note(
        f"Picks: core {len(r)} modes, NumPy reference {ref[0].size}, identical frequencies: {same}; truth 9, max freq "
        f"err {100 * np.max(np.abs(r.freq_hz / model.freq_hz - 1)):.3f} %."
    )
    h.note(f"1-minute load average of the 2 shared cores at the start and after each thread count: {', '.join(loads)}.")
    h.note("Ratios are the diagram alone's median over each row's: below 1 means the row costs more than the diagram.")
