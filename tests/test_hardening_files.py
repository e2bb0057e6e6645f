"""Files that cannot be read fully are errors naming the file (issue 12, "Defects found": Files).

A truncated universal file used to read without error and drop its truncated channel; a corrupt NPZ raised
``BadZipFile``; binary junk in a CSV a ``UnicodeDecodeError`` without the path; the ``analyze`` command printed a
traceback for a reader's ``TypeError``; a Latin-1 header came back with ``�``.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import gearoma
from gearoma import io

pytest.importorskip("pyuff")


@pytest.fixture(scope="module")
def recording(reproducer):
    x, fs, _, run = reproducer
    return gearoma.Recording(np.vstack([x, run.tacho]), fs, ("acc", "tacho"), ("m/s^2", "V"), tacho_channel="tacho")


@pytest.mark.parametrize("fraction", [0.999, 0.9, 0.6, 0.3])
def test_a_truncated_universal_file_is_an_error_not_a_missing_channel(recording, tmp_path, fraction):
    good = io.write_uff(recording, tmp_path / "good.uff").read_bytes()
    assert io.read_uff(tmp_path / "good.uff").names == ("acc", "tacho")
    cut = tmp_path / "cut.uff"
    cut.write_bytes(good[: int(len(good) * fraction)])
    with pytest.raises(ValueError, match=rf"^{cut}: a truncated or unreadable dataset at byte \d+"):
        io.read_uff(cut)


def test_a_latin1_header_keeps_its_characters(recording, tmp_path):
    good = io.write_uff(recording, tmp_path / "good.uff").read_bytes()
    other = tmp_path / "latin1.uff"
    other.write_bytes(good.replace(b"nan V/m/s^2", b"nan V/m/s\xb2 ").replace(b"m/s^2 ", b"m/s\xb2  "))
    sets = io.uff._uff_sets(other)
    assert sets[0]["ordinate_axis_units_lab"].strip() == "m/s²"
    assert sets[0]["id4"].strip() == "sensitivity=nan V/m/s²"
    back = io.read_uff(other)
    assert back.units == recording.units and np.array_equal(back.data, recording.data)


@pytest.mark.parametrize(
    "damage",
    [
        lambda b: b[: len(b) // 2],
        lambda b: b[:-1],
        lambda b: b[: len(b) // 2] + bytes([b[len(b) // 2] ^ 0xFF]) + b[len(b) // 2 + 1 :],
    ],
    ids=["half", "last-byte", "flipped-byte"],
)
def test_a_corrupt_npz_is_a_value_error_naming_the_file(recording, tmp_path, damage):
    good = io.write_npz(recording, tmp_path / "good.npz").read_bytes()
    bad = tmp_path / "bad.npz"
    bad.write_bytes(damage(good))
    with pytest.raises(ValueError, match=rf"^{bad}: not a readable \.npz file"):
        io.read_npz(bad)


@pytest.mark.parametrize(
    "arrays,match",
    [
        ({"data": np.ones((2, 10)) + 1j, "fs": 1000.0}, "data: must be real, got a complex array"),
        ({"data": np.ones((2, 10)), "fs": np.ones(3)}, "'fs' must be a real number"),
        ({"data": np.ones((2, 10)), "fs": "fast"}, "'fs' must be a real number"),
    ],
)
def test_npz_content_of_the_wrong_kind_is_a_value_error_naming_the_file(tmp_path, arrays, match):
    path = tmp_path / "odd.npz"
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match=rf"^{path}: {match}"):
        io.read_npz(path)


def test_binary_junk_in_a_csv_names_the_file_and_latin1_is_read(recording, tmp_path):
    good = io.write_csv(recording, tmp_path / "good.csv").read_bytes()
    junk = tmp_path / "junk.csv"
    junk.write_bytes(good[:500] + bytes(range(128, 256)) + good[500:])
    with pytest.raises(ValueError, match=rf"^{junk}: column .* is not numeric"):
        io.read_csv(junk)
    nul = tmp_path / "utf16.csv"
    nul.write_bytes(good.decode().encode("utf-16"))
    with pytest.raises(ValueError, match=rf"^{nul}: not a text file"):
        io.read_csv(nul)
    latin = tmp_path / "latin1.csv"
    latin.write_bytes(good.replace(b"m/s^2", b"m/s\xb2"))
    assert io.read_csv(latin).units == recording.units


@pytest.mark.parametrize(
    "arrays",
    [{"data": np.ones((2, 10)) + 1j, "fs": 1000.0}, {"data": np.ones((2, 10)), "fs": np.ones(3)}],
    ids=["complex-data", "array-fs"],
)
def test_the_analyze_command_reports_reader_errors_without_a_traceback(tmp_path, arrays):
    path = tmp_path / "odd.npz"
    np.savez(path, names=np.array(["acc", "tacho"]), **arrays)
    cmd = [sys.executable, "-m", "gearoma", "analyze", str(path), "--tacho", "tacho", "--out", str(tmp_path / "o")]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines()[-1].startswith(f"python -m gearoma analyze: error: {path}: ")
