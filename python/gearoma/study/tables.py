"""The study's tables: the seed's Table 5 layout for our data, the status of every model mode, the comparison with
the seed's published Table 5, and the CSV export."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from .._figures import db_text
from . import seed

__all__ = [
    "CSV_HEADER",
    "REASONS",
    "STATUS_HEADER",
    "census",
    "headline",
    "paper_table",
    "status_rows",
    "table",
    "table_header",
    "table_rows",
    "write_csv",
]


def table_rows(study) -> list[list[str]]:
    """Rows of :func:`table`: mode, class, then per load model Hz, identified Hz, error %, damping %, model
    damping %."""
    n = max(len(r.matches) for r in study.results)
    rows = []
    for i in range(n):
        first = next(r.matches[i] for r in study.results if i < len(r.matches))
        row = [str(i + 1), f"{first.kind} ×{first.multiplicity}"]
        for r in study.results:
            if i >= len(r.matches):
                row += ["", "", "", "", ""]
                continue
            m = r.matches[i]
            ident = not math.isnan(m.identified_freq_hz)
            row += [
                f"{m.model_freq_hz:.1f}",
                f"{m.identified_freq_hz:.1f}" if ident else "–",
                f"{100 * m.freq_error:+.2f}" if ident else "–",
                f"{100 * m.identified_damping:.2f}" if ident else "–",
                f"{100 * m.model_damping:.2f}",
            ]
        rows.append(row)
    return rows


def table_header(study) -> list[str]:
    head = ["mode", "class"]
    for load in study.loads:
        head += [f"{load:g} N·m model Hz", "ident. Hz", "error %", "damping %", "model damping %"]
    return head


def table(study) -> str:
    """The seed's Table 5 layout for our data, as printable text: per mode and load, the model frequency
    (eigen-analysis), the identified one, their error in %, the identified damping % and the model's own
    (Rayleigh) damping %. Modes are the in-plane and out-of-plane multiplets of the model inside the band."""
    head, rows = study.table_header(), study.table_rows()
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
    fmt = lambda cells: "  ".join(c.rjust(w) for c, w in zip(cells, widths))  # noqa: E731
    return "\n".join([fmt(head), "-" * len(fmt(head))] + [fmt(r) for r in rows])


STATUS_HEADER = (
    "load N·m",
    "model Hz",
    "class",
    "status",
    "crossed by",
    "share",
    "level dB",
    "η sweep",
    "overlapped by Hz",
    "ident. Hz",
    "error %",
    "ζ error %",
    "MAC",
)


def status_rows(study) -> list[list[str]]:
    """Per load and model mode (columns :data:`STATUS_HEADER`): whether the closed loop requires it and why
    not (a required mode paired outside the tolerances says so), the crossing orders, the predicted share, level and
    sweep rate, overlapping neighbours, the result."""
    cfg = study.config
    rows = []
    for r in study.results:
        for m in r.matches:
            ident = m.identified
            rows.append(
                [
                    f"{r.load:g}",
                    f"{m.model_freq_hz:.1f}",
                    f"{m.kind} ×{m.multiplicity}",
                    m.status + (", out of tolerance" if m.required and m.identified and not _within(m, cfg) else ""),
                    ", ".join(m.crossed_by) or "–",
                    f"{m.share:.2f}",
                    db_text(m.level_db),
                    "–" if math.isnan(m.sweep_rate) else f"{m.sweep_rate:.3g}",
                    ", ".join(f"{v:.0f}" for v in m.overlapped_by) or "–",
                    f"{m.identified_freq_hz:.1f}" if ident else "–",
                    f"{100 * m.freq_error:+.2f}" if ident else "–",
                    f"{100 * m.damping_error:+.1f}" if ident else "–",
                    "–" if math.isnan(m.mac) else f"{m.mac:.2f}",
                ]
            )
    return rows


#: Why a model mode is not required (:func:`~gearoma.study.closed_loop.requirements`), without the figures a reason
#: carries in parentheses ("too weak (−45 dB)").
REASONS = (
    "not crossed",
    "half-power band not swept",
    "not excited or not observed",
    "too weak",
    "swept too fast",
)


def _why(reason: str) -> str:
    """A reason without its figures: "too weak (−45 dB)" → "too weak"."""
    return reason.split(" (", 1)[0]


def _within(m, cfg) -> bool:
    return m.identified and abs(m.freq_error) <= cfg.freq_tol and abs(m.damping_error) <= cfg.damping_tol


def _reasons(study) -> list[str]:
    """:data:`REASONS`, then any other reason a mode of the study is not required for."""
    found = {_why(m.reason) for r in study.results for m in r.matches if not m.required}
    return list(REASONS) + sorted(found - set(REASONS))


def census(study) -> tuple[list[str], list[list[str]]]:
    """(header, rows), one row per load: how many model multiplets the band holds, how many are not required for
    each reason, how many are required and how many of those are identified within the tolerances, how many
    others are identified anyway (within ``match_tol``), and how many identified modes match no model multiplet."""
    cfg, reasons = study.config, _reasons(study)
    header = [
        "load N·m",
        "model multiplets in the band",
        *reasons,
        "required",
        "required, identified within tolerance",
        "not required, identified anyway",
        "identified, no model multiplet near",
    ]
    rows = []
    for r in study.results:
        others = [m for m in r.matches if not m.required]
        matched = sum(m.identified for m in r.matches)
        rows.append(
            [
                f"{r.load:g}",
                str(len(r.matches)),
                *(str(sum(_why(m.reason) == why for m in others)) for why in reasons),
                str(len(r.required)),
                str(sum(_within(m, cfg) for m in r.required)),
                str(sum(m.identified for m in others)),
                str(r.identified.freq_hz.size - matched),
            ]
        )
    return header, rows


def headline(study) -> str:
    """The study's result in a few sentences, counted over (mode, load) pairs: the model multiplets in the band,
    how many the closed loop requires and identifies within the tolerances, why the others are not required,
    and what else was identified."""
    cfg = study.config
    every = [m for r in study.results for m in r.matches]
    req = [m for m in every if m.required]
    ok = [m for m in req if _within(m, cfg)]
    others = [m for m in every if not m.required]
    counts = [(sum(_why(m.reason) == why for m in others), why) for why in _reasons(study)]
    reasons = ", ".join(f"{n} {why}" for n, why in counts if n) or "none"
    extra = sum(m.identified for m in others)
    unmatched = sum(r.identified.freq_hz.size - sum(m.identified for m in r.matches) for r in study.results)
    per_load = "/".join(str(len(r.matches)) for r in study.results)
    text = (
        f"{len(ok)} of {len(req)} required modes identified within {100 * cfg.freq_tol:g} % in frequency and "
        f"{100 * cfg.damping_tol:g} % in damping, counted over modes × {len(study.results)} loads. The band holds "
        f"{len(every)} model multiplets over the loads ({per_load} per load); {len(req)} of them are required "
        f"({len(req)}/{len(every)} = {100 * len(req) / max(len(every), 1):.0f} %), the other {len(others)} are not: "
        f"{reasons}. Of those, {extra} are identified anyway within {100 * cfg.match_tol:g} % in frequency (not "
        f"held to the tolerances); {unmatched} identified modes are paired with no model multiplet (none free within "
        f"{100 * cfg.match_tol:g} %)."
    )
    if len(req) < len(every):
        text += (
            " The closed loop therefore validates the identification of the required modes only; it says nothing "
            "about the others."
        )
    return text


def paper_table(study) -> str:
    """The seed's published Table 5 beside the study's model, one to one (:func:`gearoma.study.table5.compare_table5`):
    the k-th seed mode with the k-th model multiplet of the band, the counts within 3 % of Num and Exp per load, each
    mode's change with load beside the seed's, and the modes identified here."""
    from .table5 import compare_table5

    benches = {r.load: r.bench for r in study.results if float(r.load) in seed.TABLE5}
    lines = [f"== {load:g} N·m: the seed's Table 5 has no column for this load" for load in study.loads
             if load not in benches]  # fmt: skip
    if benches:
        lines.append(compare_table5(benches.__getitem__, tuple(benches), family=study.config.table5_family).text())
    for r in study.results:
        ident = ", ".join(
            f"{m.identified_freq_hz:.1f} Hz (ζ {100 * m.identified_damping:.2f} %)" for m in r.matches if m.identified
        )
        lines.append(f"identified at {r.load:g} N·m: {ident or 'none'}")
    return "\n".join(lines)


CSV_HEADER = (
    "load_Nm",
    "model_hz",
    "class",
    "multiplicity",
    "model_damping",
    "required",
    "status",
    "crossed_by",
    "share",
    "level_db",
    "sweep_rate",
    "identified_hz",
    "identified_damping",
    "freq_error",
    "damping_error",
    "mac",
)


def write_csv(study, path) -> Path:
    """Write one row per load and model mode (columns :data:`CSV_HEADER`; frequencies Hz, damping and errors
    as ratios, NaN where a mode is not identified) to `path`; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_HEADER)
        for r in study.results:
            for m in r.matches:
                w.writerow(
                    [
                        r.load,
                        m.model_freq_hz,
                        m.kind,
                        m.multiplicity,
                        m.model_damping,
                        m.required,
                        m.status,
                        "; ".join(m.crossed_by),
                        m.share,
                        m.level_db,
                        m.sweep_rate,
                        m.identified_freq_hz,
                        m.identified_damping,
                        m.freq_error,
                        m.damping_error,
                        m.mac,
                    ]
                )
    return path
