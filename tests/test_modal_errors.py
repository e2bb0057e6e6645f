"""Bad input to the modal estimators raises an error naming the argument."""

import numpy as np
import pytest
from synthetic_frf import frf_case, model, runup_order_function

import gearoma

F, H, _ = frf_case(n_lines=401)


def call(**kw):
    args = dict(freq_hz=F, frf=H, max_order=10)
    args.update(kw)
    return gearoma.plscf(args.pop("freq_hz"), args.pop("frf"), **args)


def with_value(v, k=7):
    h = H.copy()
    h[1, 0, k] = v
    return h


BAD = [
    (dict(frf=with_value(np.nan)), ValueError, "frf"),
    (dict(frf=with_value(np.inf)), ValueError, "frf"),
    (dict(frf=with_value(complex(0, np.nan))), ValueError, "frf"),
    (dict(freq_hz=F[:-1]), ValueError, "frf"),  # mismatched lengths
    (dict(freq_hz=np.r_[F[:5], F[4], F[6:]]), ValueError, "freq_hz"),  # duplicate
    (dict(freq_hz=F[::-1].copy()), ValueError, "freq_hz"),  # unsorted
    (dict(freq_hz=F - 10.0), ValueError, "freq_hz"),  # negative
    (dict(band=(900.0, 1200.0)), ValueError, "band"),  # outside the data
    (dict(band=(300.0, 200.0)), ValueError, "band"),
    (dict(band=(300.0, 300.5)), ValueError, "band"),  # a single line
    (dict(band="100-200"), TypeError, "band"),
    (dict(max_order=10_000), ValueError, "max_order"),  # more unknowns than equations
    (dict(max_order=0), ValueError, "max_order"),
    (dict(max_order=2.5), TypeError, "max_order"),
    (dict(min_order=20), ValueError, "min_order"),
    (dict(constraint="a1"), ValueError, "constraint"),
    (dict(weights=-np.ones(F.size)), ValueError, "weights"),
    (dict(weights=np.zeros(F.size)), ValueError, "weights"),
    (dict(weights=np.ones(F.size - 1)), ValueError, "weights"),
    (dict(frf=np.zeros((2, 2, 2, F.size))), ValueError, "frf"),
    (dict(frf="frf"), TypeError, "frf"),
]


@pytest.mark.parametrize("bad,exc,name", BAD)
def test_bad_input_names_the_argument(bad, exc, name):
    with pytest.raises(exc, match=rf"^{name}"):
        call(**bad)


def test_fewer_than_two_lines():
    with pytest.raises(ValueError, match="^freq_hz: needs at least 2"):
        gearoma.plscf(F[:1], H[..., :1], max_order=1)


def test_lsce_needs_a_uniform_grid_and_lsfd_checks_poles():
    idx = np.r_[0:100, 120:200]
    with pytest.raises(ValueError, match="^freq_hz: LSCE needs a uniform grid"):
        gearoma.lsce(F[idx], H[..., idx], max_order=4)
    with pytest.raises(ValueError, match="^poles"):
        gearoma.lsfd(F, H, np.array([-1.0 - 10.0j]))
    with pytest.raises(ValueError, match="^conjugate"):
        gearoma.lsfd(F, H, np.array([-1.0 + 10.0j]), conjugate="both")


def test_obma_rejects_objects_without_order_function_attributes():
    with pytest.raises(TypeError, match=r"order_functions\[0\]: has no attribute"):
        gearoma.obma([object()], max_order=4)
    of = runup_order_function(model(), 10.0)
    bad = type(of)(of.order, of.freq_hz, of.values[:, :-1], of.rpm)
    with pytest.raises(ValueError, match=r"order_functions\[0\]\.values"):
        gearoma.obma([bad], max_order=4)


def test_manual_selection_refuses_two_frequencies_that_pick_the_same_pole():
    """Two picks within `pick_tol` of one mode take the same poles: refused naming `freqs` (it used to surface as an
    LSFD error about coinciding `poles`, an argument the caller never gave)."""
    m = model()
    stab = gearoma.plscf(F, H, max_order=20)
    f0 = float(m.freq_hz[4])
    assert len(stab.select([f0])) == 1
    with pytest.raises(ValueError, match=r"^freqs: .* pick the same poles"):
        stab.select([f0, f0 * 1.002])
