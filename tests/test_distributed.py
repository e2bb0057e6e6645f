"""The workflows on a Dask cluster (docs/distributed.md): a LocalCluster of two single-threaded worker processes gives
the same run-ups, analyses, paper study and calibration as the local thread pool, bit for bit; a failed task names
its input and the others finish; analyze_many with out_dir keeps the results on disk."""

from __future__ import annotations

import dataclasses
import json
import pickle
import time

import numpy as np
import pytest
from distributed import Client, LocalCluster
from synthetic_runup import make_runup

import gearoma
from gearoma import Bench, Recording, io

#: Short run-ups: 0 → 300 rpm in 0.4 s (a few hundred thousand Newmark steps for three benches).
RUN = dict(rpm=(0.0, 300.0), duration=0.4, outputs=["T.ring.tangential", "mesh_force"], noise=0.01, seed=3)


@pytest.fixture(scope="module")
def client():
    with (
        LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster,
        Client(cluster) as c,
    ):
        yield c


def assert_runs_equal(a: gearoma.RunUp, b: gearoma.RunUp) -> None:
    for name in ("t", "rpm", "angle", "tacho", "mesh_force", "pulse_times", "pulse_angles"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert list(a.channels) == list(b.channels)
    for name in a.channels:
        np.testing.assert_array_equal(a.channels[name], b.channels[name], err_msg=name)
    assert a.metadata == b.metadata


def assert_modes_equal(a: gearoma.ModalResult, b: gearoma.ModalResult) -> None:
    for f in dataclasses.fields(gearoma.ModalResult):
        np.testing.assert_array_equal(getattr(a, f.name), getattr(b, f.name), err_msg=f.name)


def test_a_bench_and_a_shaft_angle_pickle_to_the_same_model():
    bench = Bench.paper(300.0, geometry="iso", bearings="hertz", damping="modal", **{"T.planet.k_x": 4e8})
    blob = pickle.dumps(bench)
    back = pickle.loads(blob)
    assert len(blob) < 20_000  # the parameters, not the matrices
    assert back.params() == bench.params()
    for a, b in zip(back.matrices(), bench.matrices()):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(back.damping_ratios(), bench.damping_ratios())
    assert back.damping_model[0] == "modal"

    run = make_runup(duration=2.0, fs=5120.0)
    angle = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs)
    again = pickle.loads(pickle.dumps(angle))
    t = np.linspace(*angle.span, 1001)
    np.testing.assert_array_equal(again.angle(t), angle.angle(t))
    assert again.report.n_edges == angle.report.n_edges


def test_simulate_many_on_the_cluster_equals_the_local_batch(client):
    benches = [Bench.paper(200.0), Bench.paper(500.0), Bench.paper(800.0, mesh_wave="trapezoid")]
    local = gearoma.simulate_many(benches, progress=False, **RUN)
    remote = gearoma.simulate_many(benches, client=client, progress=False, **RUN)
    for a, b in zip(local, remote):
        assert_runs_equal(a, b)
    # Run i's noise is child i of the seed: another seed changes it, on the cluster too.
    other = gearoma.simulate_many(benches[:1], client=client, progress=False, **{**RUN, "seed": 4})[0]
    assert not np.array_equal(other.channels["T.ring.tangential"], local[0].channels["T.ring.tangential"])
    np.testing.assert_array_equal(other.mesh_force, local[0].mesh_force)  # mesh forces get no noise


def test_a_failed_run_names_its_bench_and_the_others_finish(client):
    """fs between the two benches' minimum step rates: the carrier-driven bench (mesh order Z_ring) needs more."""
    sun, carrier = Bench.paper(200.0), Bench.paper(200.0, input_member="carrier")
    top = RUN["rpm"][1] / 60
    need = [20 * b.gear_mesh_order() * top for b in (sun, carrier)]
    assert need[0] < need[1]
    fs = 4 * float(np.ceil((need[0] + need[1]) / 8))
    options = {**RUN, "fs": fs}
    with pytest.raises(ValueError, match="fs"):
        gearoma.simulate_many([sun, carrier], progress=False, **options)
    with pytest.raises(gearoma.TaskError) as caught:
        gearoma.simulate_many([sun, carrier], client=client, progress=False, **options)
    err = caught.value
    assert [f.index for f in err.failures] == [1]
    assert err.failures[0].input == "bench 1 (load 200 N·m)" and "bench 1" in str(err)
    assert isinstance(err.failures[0].error, ValueError) and "fs" in str(err.failures[0].error)
    assert err.results[1] is None
    assert_runs_equal(err.results[0], gearoma.simulate_many([sun], progress=False, **options)[0])


def recording_files(tmp_path, n: int) -> list[str]:
    """`n` short synthetic run-ups (different seeds) as NPZ files."""
    paths = []
    for i in range(n):
        run = make_runup(duration=3.0, fs=5120.0, seed=i, components=make_runup().components[:4])
        rec = Recording(np.vstack([run.x, run.tacho]), run.fs, ("acc", "tacho"), ("m/s^2", "V"), tacho_channel="tacho")
        paths.append(str(io.write_npz(rec, tmp_path / f"run{i}.npz")))
    return paths


ANALYSIS = dict(orders=[2.0, 23.0], band=(20.0, 600.0), max_model_order=16, tacho=None)


def test_analyze_many_on_the_cluster_equals_local_and_reports_bad_files(client, tmp_path):
    paths = recording_files(tmp_path, 3)
    (tmp_path / "notes.txt").write_text("not a recording")
    inputs = [paths[0], str(tmp_path / "missing.npz"), paths[1], str(tmp_path / "notes.txt"), paths[2]]
    local = gearoma.analyze_many(inputs, progress=False, **ANALYSIS)
    remote = gearoma.analyze_many(inputs, client=client, progress=False, **ANALYSIS)
    for batch in (local, remote):
        assert [f.index for f in batch.failures] == [1, 3]
        assert [f.input for f in batch.failures] == [inputs[1], inputs[3]]
        assert isinstance(batch.failures[0].error, FileNotFoundError)
        assert "unknown format" in str(batch.failures[1].error)
        assert [e["status"] for e in batch.entries] == ["ok", "failed", "ok", "failed", "ok"]
    for i in (0, 2, 4):
        a, b = local.analyses[i], remote.analyses[i]
        assert len(a.modes) > 0
        assert_modes_equal(a.modes, b.modes)
        for fa, fb in zip(a.order_functions, b.order_functions):
            np.testing.assert_array_equal(fa.values, fb.values)
        np.testing.assert_array_equal(a.angle.pulse_times, b.angle.pulse_times)
        # The returned diagram recomputes its core fit only when asked (here a new selection): the same, bit for bit.
        assert_modes_equal(a.stabilization.select(tol_mac=0.2), b.stabilization.select(tol_mac=0.2))
    assert local.entries == remote.entries
    with pytest.raises(ValueError, match="missing.npz"):
        remote.modes(1)


def _held_keys(client, within_s: float) -> dict:
    """Keys each worker holds, read again until none holds any or `within_s` seconds have passed."""
    deadline = time.monotonic() + within_s
    while True:
        held = client.run(lambda dask_worker: len(dask_worker.data))
        if not any(held.values()) or time.monotonic() > deadline:
            return held
        time.sleep(0.1)


def test_analyze_many_with_out_dir_writes_each_result_and_keeps_none_in_memory(client, tmp_path):
    paths = recording_files(tmp_path, 4)
    in_memory = gearoma.analyze_many(paths, progress=False, **ANALYSIS)
    batch = gearoma.analyze_many(paths, client=client, out_dir=tmp_path / "out", progress=False, **ANALYSIS)
    assert batch.analyses is None
    doc = json.loads(batch.manifest.read_text())
    assert doc["format"] == "gearoma.analysis_batch/1"
    assert [e["input"] for e in doc["entries"]] == paths
    assert all((tmp_path / "out" / e["output"]).is_file() for e in doc["entries"])
    for i in range(len(paths)):
        assert_modes_equal(batch.modes(i), in_memory.modes(i))
        assert doc["entries"][i]["freq_hz"] == [float(f) for f in in_memory.modes(i).freq_hz]
    # Each task's result left the cluster once gathered: no worker keeps an analysis. Workers drop a gathered key
    # when the scheduler's release reaches them, asynchronously: on a loaded machine that can lag the gather, so
    # the count is read until it is zero or 30 s have passed.
    assert _held_keys(client, within_s=30.0) == {w: 0 for w in client.scheduler_info()["workers"]}
    reread = gearoma.AnalysisBatch.load(tmp_path / "out")
    assert reread.entries == batch.entries
    assert_modes_equal(reread.modes(3), in_memory.modes(3))
    ax = batch.plot()
    assert len(ax.collections[0].get_offsets()) == sum(len(e["freq_hz"]) for e in batch.entries)


def test_a_small_paper_study_on_the_cluster_equals_local(client):
    options = dict(duration=4.0, noise=0.02, seed=2, progress=False)
    local = gearoma.paper_study((200.0, 800.0), **options)
    remote = gearoma.paper_study((200.0, 800.0), client=client, **options)
    assert remote.loads == local.loads
    for a, b in zip(local.results, remote.results):
        assert len(a.identified) > 0
        assert_runs_equal(a.runup, b.runup)
        assert_modes_equal(a.identified, b.identified)
        assert a.bench.params() == b.bench.params()
        np.testing.assert_array_equal(a.modes.freq_hz, b.modes.freq_hz)
    assert remote.table() == local.table()
    assert remote.status_rows() == local.status_rows()


def test_calibration_starts_on_the_cluster_equal_the_local_starts(client):
    groups = {"ring": ["R.ring.k_x", "R.ring.k_y", "T.ring.k_x", "T.ring.k_y"], "shafts": ["sun_shaft.k_torsion"]}
    truth = {"ring": 1.6, "shafts": 0.7}
    targets = {}
    for load in (200.0, 800.0):
        base = Bench.paper(load)
        p = base.params()
        m = base.with_params({n: p[n] * truth[g] for g, names in groups.items() for n in names}).modes()
        targets[load] = np.array([np.exp(np.log(m.freq_hz[g]).mean()) for g in m.multiplets()[:6]])
    options = dict(bounds=(0.2, 5.0), n_starts=3, seed=1, max_evaluations=40, progress=False)
    local = gearoma.calibrate(targets, groups, **options)
    remote = gearoma.calibrate(targets, groups, client=client, **options)
    assert remote.factors == local.factors
    np.testing.assert_array_equal(remote.covariance, local.covariance)
    assert remote.fits == local.fits
    assert remote.options == local.options
    assert abs(local.factors["ring"] / 1.6 - 1) < 1e-3


def test_a_client_that_is_not_a_dask_client_is_refused():
    with pytest.raises(TypeError, match="client: expected a dask.distributed.Client"):
        gearoma.simulate_many([200.0], client="tcp://scheduler:8786", progress=False)
    with pytest.raises(TypeError, match="client"):
        gearoma.analyze_many(["a.npz"], client=object(), progress=False)
