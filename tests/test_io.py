"""Recording and the readers/writers of gearoma.io: round trips, unit handling and clear errors."""

import sys
from types import SimpleNamespace

import numpy as np
import pytest

from gearoma import io
from gearoma.recording import FrequencyResponse, Recording


def make_recording(n=3000, fs=2560.0):
    rng = np.random.default_rng(7)
    t = np.arange(n) / fs
    acc = rng.standard_normal((2, n)) * [[0.3], [1.7]]
    tacho = np.where((t * 13.0) % 1.0 < 0.5, 5.0, 0.0)
    return Recording(
        np.vstack([acc, tacho]),
        fs,
        ("ring_R", "ring_T", "tacho"),
        ("g", "m/s²", "V"),
        sensitivity=[0.1016, 0.0103, np.nan],
        tacho_channel="tacho",
        start_time=0.25,
        metadata={"load": 200},
    )


def assert_same(a: Recording, b: Recording, rtol=0.0):
    assert a.names == b.names and a.units == b.units and a.tacho_channel == b.tacho_channel
    assert a.fs == b.fs
    assert a.start_time == pytest.approx(b.start_time, abs=1e-9)
    np.testing.assert_allclose(a.data, b.data, rtol=rtol, atol=0)


def test_recording_access_and_units():
    r = make_recording()
    assert r.units == ("g", "m/s^2", "V")  # spellings canonicalised
    assert r.duration == pytest.approx(3000 / 2560)
    np.testing.assert_array_equal(r.tacho, r.data[2])
    np.testing.assert_array_equal(r.channel("ring_T"), r.data[1])
    assert r.response_channels == ("ring_R", "ring_T")
    si = r.to_si()
    assert si.units == ("m/s^2", "m/s^2", "V")
    np.testing.assert_allclose(si.data[0], r.data[0] * 9.80665)
    assert si.sensitivity[0] == pytest.approx(0.1016 / 9.80665)  # same transducer, V per m/s²
    assert "3 channels" in repr(r)
    with pytest.raises(ValueError, match="no channel named 'nope'"):
        r.channel("nope")


@pytest.mark.parametrize(
    "kw,msg",
    [
        (dict(data=np.zeros((2, 10)), names=("a",), units=("V", "V")), "names"),
        (dict(data=np.zeros((2, 10)), names=("a", "a"), units=("V", "V")), "duplicate"),
        (dict(data=np.array([[0.0, np.nan]]), names=("a",), units=("V",)), "non-finite"),
        (dict(data=np.zeros((1, 10)), names=("a",), units=("V",), fs=0.0), "fs"),
        (dict(data=np.zeros((1, 10)), names=("a",), units=("V",), tacho_channel="b"), "tacho_channel"),
        (dict(data=np.zeros((1, 10)), names=("a",), units=("V",), sensitivity=[-1.0]), "sensitivity"),
    ],
)
def test_recording_rejects_bad_fields(kw, msg):
    kw.setdefault("fs", 100.0)
    with pytest.raises(ValueError, match=msg):
        Recording(**kw)


def test_uff58_round_trip_is_exact(tmp_path):
    r = make_recording()
    back = io.read_uff(io.write_uff(r, tmp_path / "run.uff"))
    assert_same(r, back)  # binary 58, double precision: bit-exact
    np.testing.assert_allclose(back.sensitivity, r.sensitivity, equal_nan=True)


# pyuff writes 58b by reopening the file by name and leaves its last handle to the garbage collector: the oracle
# below calls it, so this one test ignores the ResourceWarning (gearoma's own writer owns its handle).
@pytest.mark.filterwarnings("ignore:unclosed file:ResourceWarning")
def test_our_58b_writer_writes_the_bytes_pyuffs_writer_writes(tmp_path):
    import pyuff

    r = make_recording()
    sets = [io.uff._uff58_time_set(r, i) for i in range(r.n_channels)]
    pyuff.UFF(str(tmp_path / "pyuff.uff")).write_sets([dict(s) for s in sets], mode="add")
    write_58(tmp_path / "ours.uff", sets)
    assert (tmp_path / "ours.uff").read_bytes() == (tmp_path / "pyuff.uff").read_bytes()


def test_uff58_from_another_writer_uses_the_abscissa_increment(tmp_path):
    import pyuff

    r = make_recording(fs=3000.0)
    ds = io.uff._uff58_time_set(r, 0)
    ds.update(id3="", id4="", id5="", binary=0)  # an ASCII file without gearoma's markers
    pyuff.UFF(str(tmp_path / "plain.uff")).write_sets([ds], mode="add")
    back = io.read_uff(tmp_path / "plain.uff")
    assert back.fs == pytest.approx(3000.0, rel=1e-5)  # 6 printed digits of 1/fs
    assert back.tacho_channel is None and np.isnan(back.sensitivity[0])


def test_tdms_round_trip_is_exact(tmp_path):
    r = make_recording()
    back = io.read_tdms(io.write_tdms(r, tmp_path / "run.tdms"))
    assert_same(r, back)


def test_csv_and_npz_round_trips(tmp_path):
    r = make_recording(n=500)
    back = io.read_csv(io.write_csv(r, tmp_path / "run.csv"), tacho="tacho")
    assert back.fs == pytest.approx(r.fs, rel=1e-9)
    np.testing.assert_allclose(back.data, r.data, rtol=1e-15)
    assert back.units == r.units
    back = io.read_npz(io.write_npz(r, tmp_path / "run.npz"))
    assert_same(r, back)
    assert back.metadata["load"] == 200


def test_modes_uff55_read_back_with_pyuff(tmp_path):
    import pyuff

    rng = np.random.default_rng(3)
    shapes = rng.standard_normal((4, 3)) + 1j * rng.standard_normal((4, 3))
    modes = SimpleNamespace(
        freq_hz=np.array([66.31, 151.27, 514.9]), damping=np.array([0.0336, 0.041, 0.0512]), shapes=shapes
    )
    path = io.write_modes_uff(modes, tmp_path / "modes.uff")
    sets = pyuff.UFF(str(path)).read_sets()
    assert [s["type"] for s in sets] == [164, 55, 55, 55]
    for k, s in enumerate(sets[1:]):
        lam = s["eig"]
        assert abs(lam) / (2 * np.pi) == pytest.approx(modes.freq_hz[k], rel=1e-5)
        assert -lam.real / abs(lam) == pytest.approx(modes.damping[k], rel=1e-4)
        np.testing.assert_allclose(s["r1"], shapes[:, k], rtol=1e-4, atol=1e-5 * np.abs(shapes).max())


def test_uff58_frf_round_trip(tmp_path):
    f = np.linspace(10, 500, 50)
    h = np.array([[(o + 1j * r) / (1 + 1j * f / 100) for r in (1, 2)] for o in (1, 2, 3)])
    fr = FrequencyResponse(f, h, ("a", "b", "c"), ("f1", "f2"), "m/s^2/N")
    back = io.read_uff(io.write_uff(fr, tmp_path / "frf.uff"))
    assert isinstance(back, FrequencyResponse)
    assert back.outputs == fr.outputs and back.references == fr.references and back.unit == "m/s^2/N"
    np.testing.assert_array_equal(back.frf, h)
    np.testing.assert_allclose(back.freq_hz, f, rtol=1e-5)  # abscissa printed with 6 digits


# --- errors -------------------------------------------------------------------------------------------------------
def test_missing_file_names_it(tmp_path):
    for reader in (io.read_uff, io.read_tdms, io.read_npz, lambda p: io.read_csv(p, fs=1.0)):
        with pytest.raises(FileNotFoundError, match="nope"):
            reader(tmp_path / "nope")


def test_uff_without_dataset_58(tmp_path):
    import pyuff

    pyuff.UFF(str(tmp_path / "units.uff")).write_sets(
        [
            {
                "type": 164,
                "units_code": 1,
                "units_description": "SI",
                "temp_mode": 2,
                "length": 1.0,
                "force": 1.0,
                "temp": 1.0,
                "temp_offset": 273.15,
            }
        ],
        mode="add",
    )
    with pytest.raises(ValueError, match="units.uff: contains no dataset 58"):
        io.read_uff(tmp_path / "units.uff")


def write_58(path, sets):
    with open(path, "wb") as fh:
        for ds in sets:
            io.uff._write_uff58(fh, ds)


def test_channels_of_different_lengths_or_rates(tmp_path):
    a, b = make_recording(n=100), make_recording(n=120)
    write_58(tmp_path / "len.uff", [io.uff._uff58_time_set(a, 0), io.uff._uff58_time_set(b, 1)])
    with pytest.raises(ValueError, match="len.uff: channels have different lengths"):
        io.read_uff(tmp_path / "len.uff")
    c = make_recording(n=100, fs=5000.0)
    write_58(tmp_path / "fs.uff", [io.uff._uff58_time_set(a, 0), io.uff._uff58_time_set(c, 1)])
    with pytest.raises(ValueError, match="fs.uff: channels have different sample rates"):
        io.read_uff(tmp_path / "fs.uff")


def test_unknown_tacho_and_non_numeric_csv(tmp_path):
    r = make_recording(n=50)
    with pytest.raises(ValueError, match="tacho: no channel named 'zebra'.*run.uff"):
        io.read_uff(io.write_uff(r, tmp_path / "run.uff"), tacho="zebra")
    p = tmp_path / "bad.csv"
    p.write_text("time [s],acc [g]\n0.0,1.0\n0.001,oops\n")
    with pytest.raises(ValueError, match=r"bad.csv: column 'acc' is not numeric \(line 3: 'oops'\)"):
        io.read_csv(p)
    p.write_text("acc [g]\n1.0\n2.0\n")
    with pytest.raises(ValueError, match="fs: .* has no time column"):
        io.read_csv(p)


def test_failed_write_leaves_nothing_behind(tmp_path, monkeypatch):
    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(io.uff, "_write_uff58", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        io.write_uff(make_recording(n=10), tmp_path / "x.uff")
    assert list(tmp_path.iterdir()) == []


def test_without_the_io_extra_the_error_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyuff", None)  # import pyuff now raises ImportError
    with pytest.raises(ImportError, match=r"pip install 'gearoma\[io\]'"):
        io.read_uff(tmp_path / "x.uff")
