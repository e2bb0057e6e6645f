"""The paper study's report: figures that mirror the seed's (Fig. 5–14), the tables, the run parameters."""

from __future__ import annotations

import math
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from .. import _figures
from .._report import Report
from . import seed, tables
from .closed_loop import TABLE_HEADER, closed_loop, closed_loop_cells, closed_loop_summary
from .tracks import plot_tracks


def _fig_speed(study, plt):
    fig, ax = plt.subplots(figsize=(7, 3.8), constrained_layout=True)
    r = study.results[0]
    ax.plot(r.runup.t, r.runup.rpm, lw=2, color="0.6", label="simulated input speed")
    for res in study.results:
        t, rpm = res.rpm_from_tacho
        ax.plot(t, rpm, lw=1, label=f"from the tacho, {res.load:g} N·m")
    ax.set(xlabel="time [s]", ylabel="input (sun) shaft speed [rpm]", title="Input rotational speed (seed Fig. 5)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def _fig_mesh_stiffness(study, plt):
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True, sharey=True)
    for ax, (t0, t1) in zip(axes, ((2.0, 2.15), (9.9, 9.93))):
        for res in study.results:
            run = res.runup
            t = np.linspace(t0, t1, 6000)  # finer than the output rate: the dips last < 1 output sample at speed
            phi = res.bench.gear_mesh_order() * np.interp(t, run.t, run.angle)
            j = res.bench.mesh_labels.index("T.ring-planet1")
            ax.plot(t, res.bench.mesh_stiffness(phi)[j] / 1e8, lw=1, label=f"{res.load:g} N·m")
        ax.set(xlabel="time [s]", title=f"{t0:g}–{t1:g} s")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("ring–planet 1 mesh stiffness [10⁸ N/m]")
    axes[1].legend(fontsize=8)
    fig.suptitle("Ring–planet mesh stiffness during the run-up (seed Fig. 6)")
    return fig


def _fig_acceleration(study, plt, sensor: str):
    fig, axes = _figures.grid(len(study.results), width=10.0, row_height=2.6, sharex=True)
    for ax, res in zip(axes, study.results):
        ax.plot(res.runup.t, res.runup.channels[sensor], lw=0.3)
        ax.set(title=f"{res.load:g} N·m", xlabel="time [s]", ylabel="acceleration [m/s²]")
    fig.suptitle(f"Simulated {sensor} acceleration (seed Fig. 7/8)")
    return fig


def _fig_spectrograms(study, sensor_index: int, sensor: str):
    fig, axes = _figures.grid(len(study.results))
    for ax, res in zip(axes, study.results):
        _figures.spectrogram(ax, res.analysis, channel=sensor_index, max_hz=1500.0, title=f"{res.load:g} N·m")
    fig.suptitle(f"STFT of {sensor}, Hamming, 2 Hz/line (seed Fig. 9/10)")
    return fig


def _fig_order_maps(study, sensor_index: int, sensor: str):
    fig, axes = _figures.grid(len(study.results))
    for ax, res in zip(axes, study.results):
        _figures.order_map(ax, res.analysis, channel=sensor_index, title=f"{res.load:g} N·m (dashed: analysed orders)")
    fig.suptitle(f"rpm–order maps of {sensor} (seed Fig. 11)")
    return fig


def plot_load_trends(study, axes=None):
    """Frequency, frequency error and damping of the identified modes vs load (the seed's Fig. 14) on three axes
    (created if not given); returns them."""
    fig, axes = _figures.row_of_axes(axes, 3, (14, 4.2))
    loads = np.array(study.loads)
    n = max(len(r.matches) for r in study.results)
    for i in range(n):
        ms = [r.matches[i] if i < len(r.matches) else None for r in study.results]
        model = np.array([m.model_freq_hz if m else np.nan for m in ms])
        ident = np.array([m.identified_freq_hz if m else np.nan for m in ms])
        zi = np.array([100 * m.identified_damping if m else np.nan for m in ms])
        zm = np.array([100 * m.model_damping if m else np.nan for m in ms])
        if np.all(np.isnan(ident)):
            continue
        first = next(m for m in ms if m)
        (line,) = axes[0].plot(loads, model, "--", lw=1)
        axes[0].plot(
            loads,
            ident,
            "o-",
            color=line.get_color(),
            label=f"{first.kind}, {first.model_freq_hz:.0f} Hz at {loads[0]:g} N·m",
        )
        axes[1].plot(loads, 100 * (ident - model) / model, "o-", color=line.get_color())
        axes[2].plot(loads, zm, "--", color=line.get_color())
        axes[2].plot(loads, zi, "o-", color=line.get_color())
    seed_loads = np.array(seed.LOADS)
    seed_z = [np.mean(seed.table5(L)[:, 3]) for L in seed_loads]
    axes[2].plot(seed_loads, seed_z, "k^-", label="seed Table 5 mean (exp.)")
    axes[0].set(xlabel="load [N·m]", ylabel="natural frequency [Hz]", title="(a) frequency: identified (o), model (--)")
    axes[1].set(xlabel="load [N·m]", ylabel="identified − model [%]", title="(b) frequency error")
    axes[2].set(xlabel="load [N·m]", ylabel="damping ratio [%]", title="(c) damping: identified (o), Rayleigh (--)")
    for ax in (axes[0], axes[2]):
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("Load dependence of the identified modes (seed Fig. 14)")
    return axes


def _table5(study):
    """The one-to-one comparison of the study's benches with the seed's Table 5 at the loads it has, or None."""
    from .table5 import compare_table5

    benches = {r.load: r.bench for r in study.results if float(r.load) in seed.TABLE5}
    if not benches:
        return None
    return compare_table5(benches.__getitem__, tuple(benches), family=study.config.table5_family)


def seed_order_levels(res, harmonic: int = 5, sideband: int = 1) -> dict[str, float]:
    """Per sensor, the peak over rpm of order l·gmf + s·c (default the seed's 64.4 = 5·GMF + c) in the analysis'
    order map, dB re the strongest analysed order at that sensor (−inf where the map holds exactly zero)."""
    from ..analysis import _level

    gmf, c = res.bench.gear_mesh_order(), res.bench.orders()["carrier"]
    om = res.analysis.order_map
    out = {}
    for i, name in enumerate(om.channels):
        one = replace(om, values=om.values[i : i + 1], channels=(name,))
        ref = max(_level(one, p.order) for p in res.analysis.orders) if res.analysis.orders else 0.0
        with np.errstate(divide="ignore"):
            out[name] = float(20 * np.log10(_level(one, harmonic * gmf + sideband * c) / ref)) if ref > 0 else math.nan
    return out


def _seed_order_section(rep: Report, study) -> None:
    """Why the seed's order 64.4 (5·GMF + c) is, or is not, among the analysed orders."""
    rep.heading("The seed's order 64.4 (5·GMF + c)")
    r0 = study.results[0]
    gmf, c = r0.bench.gear_mesh_order(), r0.bench.orders()["carrier"]
    n_planets = int(r0.bench.params()["R.n_planets"])
    error = {k: v for k, v in r0.bench.params().items() if k.endswith("planet_position_error") and v != 0.0}
    rows = []
    for r in study.results:
        plus, minus = seed_order_levels(r, 5, 1), seed_order_levels(r, 5, -1)
        analysed = any(abs(p.order - (5 * gmf + c)) < 1e-6 for p in r.orders)
        for name in plus:
            rows.append(
                [f"{r.load:g}", name, _figures.db_text(plus[name], 1), _figures.db_text(minus[name], 1),
                 "yes" if analysed else "no"]
            )  # fmt: skip
    symmetric = (
        f"The seed analyses order 64.4 = 5·GMF + c = {5 * gmf + c:.3f}. In this model the {n_planets} planets are "
        "equally spaced and identical, so the mesh forces of the planets cancel in every ring translation except "
        f"those their phasing lets through: mesh harmonic 5 reaches the ring's translation whirling one way only, "
        f"seen by a housing sensor at 5·GMF − c = {5 * gmf - c:.3f}, while 5·GMF + c holds only the floor of the "
        "order map (the table: the leakage of 5·GMF − c, 2c away, and the simulation's numerical floor). It is a "
        "candidate of every analysis but stays below the picking threshold "
        f"({study.config.analysis.order_level_db:g} dB under the strongest candidate), so it is not analysed. That "
        "the seed sees it points to an asymmetry of the real bench (planet position or tooth errors, unequal load "
        "sharing). Bench.paper(load, **{'R.planet_position_error': δ, 'T.planet_position_error': δ}) displaces "
        "planet 1 by δ rad (docs/model.md §3.1, §6.4) and lets the sideband through, to first order in δ "
        "(about −29 dB re 5·GMF − c at δ = 1 mrad in the model's prediction). With the study's "
        f"{study.config.analysis.revs_per_block:g}-revolution COT blocks, though, 5·GMF ± c lie "
        f"{2 * c:.3f} orders apart, inside one Hann main lobe ({2 / study.config.analysis.revs_per_block:g} "
        "orders): only the stronger would enter OBMA. Separating them takes blocks of more than "
        f"{2 / (2 * c):.1f} revolutions, or Vold–Kalman order functions (method='vold_kalman')."
    )
    asymmetric = (
        f"The seed analyses order 64.4 = 5·GMF + c = {5 * gmf + c:.3f}. This bench has planet position errors "
        f"({', '.join(f'{k} = {v:g} rad' for k, v in error.items())}), which break the cyclic symmetry, so mesh "
        "harmonic 5 also reaches the ring's translation whirling the other way, seen at 5·GMF + c; the table "
        "gives its level beside 5·GMF − c, and whether it passed the picking threshold."
    )
    rep.paragraph(asymmetric if error else symmetric)
    rep.table(
        ["load N·m", "sensor", "5·GMF + c dB", "5·GMF − c dB", "5·GMF + c analysed"],
        rows,
        caption="Peak over rpm in the order map, dB re the strongest analysed order at that sensor.",
    )


def _band(band) -> str:
    return "on the order functions' span" if band is None else f"in {band[0]:g}–{band[1]:g} Hz"


def write_report(study, out_dir) -> Path:
    """Write the study's report (see :meth:`gearoma.study.Study.report`)."""
    from .. import __version__

    plt = _figures.plt()
    out = Path(out_dir)
    rep = Report(out, "gearoma paper study: order-based modal analysis of the back-to-back planetary bench")
    cfg = study.config
    a = cfg.analysis
    main_sensor = cfg.sensors[0]
    rep.paragraph(
        f"gearoma {__version__}. Loads {', '.join(f'{v:g}' for v in study.loads)} N·m; "
        f"{cfg.duration:g} s linear run-up "
        f"{cfg.rpm[0]:g} → {cfg.rpm[1]:g} rpm of the input (sun) shaft, Newmark at {cfg.fs:g} Hz, outputs at "
        f"{cfg.fs_out:g} Hz; shaft angle from the simulated {cfg.tacho_ppr}-pulse/rev tacho; order functions by "
        f"{a.method} on {a.revs_per_block:g}-revolution blocks; OBMA (pLSCF) up to model order "
        f"{a.max_model_order} {_band(a.band)} with automatic selection. The same chain as for a measurement "
        "(gearoma.analyze on run.to_recording()), given the orders the model predicts."
    )
    rep.heading("Summary")
    rep.paragraph(
        tables.headline(study) + " A mode is required when an analysed order sweeps through its half-power band, a "
        f"sensor sees it within {cfg.visibility_level_db:g} dB of the load's strongest predicted response and it is "
        f"swept quasi-statically (η ≤ {cfg.max_sweep_rate:g}), all decided from the model alone (criteria and the "
        "table mode by mode below); the reference is the model's own value (eigen-analysis at mean stiffness, Rayleigh "
        f"damping). Wall time {study.timings.get('total_s', float('nan')):.1f} s "
        f"(simulation {study.timings.get('simulation_s', float('nan')):.1f} s)."
    )
    header, rows = tables.census(study)
    rep.table(header, rows, caption="Per load: the model multiplets of the band, why those not required are not, "
              "and what was identified.")  # fmt: skip
    t5 = _table5(study)
    if t5 is not None:
        num, exp = t5.within("num"), t5.within("exp")
        rep.paragraph(
            "Against the seed's published Table 5, paired one to one by count and order (the k-th seed mode with the "
            "k-th model multiplet from 0.9 × the lowest seed frequency up): "
            + "; ".join(
                f"{load:g} N·m {n}/{t5.num[i].size} Num and {e}/{t5.exp[i].size} Exp within 3 %"
                for i, (load, n, e) in enumerate(zip(t5.loads, num, exp))
            )
            + " (details below)."
            + (
                f" The k-th pairs hold different model multiplets at {t5.loads[0]:g} and {t5.loads[-1]:g} N·m (a "
                "multiplet falls below the low edge with load), so the change with load of the k-th pair is not one "
                "mode's change."
                if t5.shifted()
                else ""
            )
        )
    rep.heading("Identified vs model modes (the seed's Table 5 layout)")
    rep.table(
        study.table_header(),
        study.table_rows(),
        caption="Per mode and load: model frequency (eigen-analysis at mean stiffness), identified frequency, "
        "error, identified damping and the model's Rayleigh damping.",
    )
    rep.heading("The closed loop mode by mode")
    loop_rows = closed_loop(study)
    summary = closed_loop_summary(study, loop_rows)
    rep.paragraph(
        "Required modes identified within the tolerances, per load: "
        + "; ".join(f"{load:g} N·m {ok}/{n}" for load, (ok, n) in summary.items())
        + ". A model multiplet of the band is required when all three hold, decided from the model alone (its "
        "first-order prediction of the order functions, gearoma.study.OrderResponseModel): crossed (an analysed "
        "mesh harmonic l's carrier-frame frequency l·f_m sweeps through its half-power band f ± ζf in that order "
        "function's speed range, inside the analysis band); "
        "seen (for a crossing order and a sensor, the mode's own resonance response |(c·φ)(φᵀF_l)|/(2ζ) lies "
        f"within {cfg.visibility_level_db:g} dB of the strongest such response of the load); swept slowly "
        f"(η = (df/dt)/(2ζf)² ≤ {cfg.max_sweep_rate:g} for the slowest order that sees it; needs s: the run-up "
        "length at which it would be). A neighbour's overlap does not excuse a mode. Identified modes are paired "
        f"one to one within {100 * cfg.match_tol:g} % (least total distance); pass: within "
        f"{100 * cfg.freq_tol:g} % in frequency and {100 * cfg.damping_tol:g} % in damping; σ: the identification's "
        "noise standard deviation."
    )
    rep.table(list(TABLE_HEADER), closed_loop_cells(study, loop_rows))
    rep.heading("Diagnostics per mode")
    rep.paragraph(
        "crossed by: the analysed orders that sweep through the mode. share: in the model's prediction, the mode's "
        "|contribution| over Σ|contributions| at its own frequency, at the best (order, sensor); level: its "
        "resonance response re the load's strongest. overlapped by: seen neighbours closer than the sum of the two "
        "half-power half-widths (ζ_k f_k + ζ_j f_j), which bias a joint fit (reported, not used). η sweep at the "
        "crossing. MAC: identified shape vs the predicted residues at the same outputs, per order over its sensors "
        "(each order has its own unknown excitation, so shapes are defined up to a factor per order), weighted by "
        f"the predicted residues. OBMA runs on the {a.frame}-frame "
        "frequency of each order function: a mesh harmonic seen through a carrier sideband l·GMF ± c is excited at "
        "l·f_m in the carrier frame, where the model's modes are (the housing-frame frequency is off by ±f_c)."
    )
    rep.table(list(study.STATUS_HEADER), study.status_rows())
    study.to_csv(out / "modes.csv")
    rep.paragraph("The same per load and mode, with full precision: modes.csv.")
    rep.heading("Analysed orders")
    rep.paragraph(
        f"Orders closer than the {a.revs_per_block:g}-revolution blocks' main lobe to a stronger one "
        "stay out of OBMA (they would be leaked copies of it)."
    )
    rows = []
    for r in study.results:
        fitted = {round(fo.order, 9): fo.channels for fo in r.obma_inputs}
        for p in r.orders:
            chans = fitted.get(round(p.order, 9))
            rows.append(
                [f"{r.load:g}", p.label, p.source, _figures.db_text(p.level_db, 1), ", ".join(chans or ()) or "no"]
            )
    rep.table(["load N·m", "order", "source", "level in the order map dB", "in OBMA (sensors)"], rows)
    _seed_order_section(rep, study)
    rep.heading("Comparison with the seed's published Table 5")
    if study.config.calibration is None:
        rep.paragraph(
            "The model follows the seed's Tables 1–4 as read consistently in docs/model.md. It does not reproduce "
            "the seed's Table 5: between 80 and 550 Hz this model has no in-plane mode at all (only ring axial "
            "modes, which a tangential sensor cannot see), while the seed lists 13 numerical modes; only the "
            "torsional loop mode corresponds in kind to the seed's first mode, and its load trend is opposite (it "
            "falls with the reaction-ring inertia of Table 4). The table below pairs the k-th seed mode with the "
            "k-th model mode of the band (docs/calibration.md §6)."
        )
    else:
        rep.paragraph(
            "The model is Bench.paper scaled by a calibration (docs/calibration.md). The table below pairs the "
            "k-th seed mode with the k-th model mode of the band, by count and order, and gives each mode's change "
            "with load beside the seed's."
        )
    rep.code(study.paper_table())
    rep.heading("Figures")
    rep.figure(
        _fig_speed(study, plt),
        "fig05_speed",
        "Input speed: the simulated profile and the speed recovered from the tacho signal.",
    )
    rep.figure(
        _fig_mesh_stiffness(study, plt),
        "fig06_mesh_stiffness",
        "Ring–planet mesh stiffness at the start and the end of the run-up.",
    )
    for i, sensor in enumerate(cfg.sensors):
        rep.figure(
            _fig_acceleration(study, plt, sensor), f"fig07_acceleration_{i}", f"{sensor} acceleration vs time per load."
        )
    rep.figure(_fig_spectrograms(study, 0, main_sensor), "fig09_spectrograms", f"Spectrograms of {main_sensor}.")
    rep.figure(
        _fig_order_maps(study, 0, main_sensor),
        "fig11_order_maps",
        f"Order maps of {main_sensor}: dB re each map's maximum, {_figures.MAP_RANGE_DB:g} dB shown, zoomed on the "
        f"analysed orders (± {_figures.ORDER_MARGIN:g}), which are dashed and named.",
    )
    for res in study.results:
        tag = f"{res.load:g}".replace(".", "_")
        fig = _figures.order_functions(
            res.analysis,
            channel=0,
            unit="m/s²",
            title=f"Order functions of {main_sensor}, {res.load:g} N·m (seed Fig. 12/13)",
        )
        rep.figure(
            fig,
            f"fig12_order_functions_{tag}",
            f"Order functions (amplitude and phase vs rpm), {res.load:g} N·m; a phase is drawn only where its "
            f"order's amplitude is within {_figures.PHASE_FLOOR_DB:g} dB of that order's maximum.",
        )
        fig = _figures.stabilization(
            res.analysis,
            model_hz=[m.model_freq_hz for m in res.matches],
            unit="m/s²",
            title=f"Stabilization diagram, {res.load:g} N·m (dotted: model modes)",
        )
        rep.figure(
            fig,
            f"stabilization_{tag}",
            f"{res.load:g} N·m. {_figures.STABILIZATION_CAPTION} Dotted: the model's multiplets in the band.",
        )
    rep.figure(
        plot_tracks(study)[0].figure,
        "fig14_tracks",
        "Modes tracked across loads (MAC and frequency, Hungarian pairing), ±2σ, with the seed's Table 5.",
    )
    rep.figure(plot_load_trends(study)[0].figure, "fig14_load_trends", "Identified vs model modes across loads.")
    rep.heading("Run parameters")
    rep.code("\n".join(f"{k} = {v}" for k, v in asdict(cfg).items() if k != "analysis"))
    rep.code("\n".join(f"analysis.{k} = {v}" for k, v in asdict(a).items()))
    used = study.results[0].analysis.settings
    rep.paragraph(
        f"At each load the analysis also gets the model's {len(used.candidates)} candidate orders (mesh harmonics "
        f"l ≤ {cfg.max_harmonic} and their carrier sidebands whose excitation reaches the band) and an order map up "
        f"to order {used.max_order:.2f} (StudyConfig.analysis_for(bench); each LoadStudy.analysis.settings holds "
        "the settings as used)."
    )
    rep.code("\n".join(f"{k} = {v:.2f}" for k, v in study.timings.items()))
    return rep.write()
