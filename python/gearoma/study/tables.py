"""The study's tables: the seed's Table 5 layout for our data, the status of every model mode, the comparison with
the seed's published Table 5, and the CSV export."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from . import seed

__all__ = [
    "CSV_HEADER",
    "STATUS_HEADER",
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
    not, the crossing orders, the predicted share, level and sweep rate, overlapping neighbours, the result."""
    rows = []
    for r in study.results:
        for m in r.matches:
            ident = m.identified
            rows.append(
                [
                    f"{r.load:g}",
                    f"{m.model_freq_hz:.1f}",
                    f"{m.kind} ×{m.multiplicity}",
                    m.status,
                    ", ".join(m.crossed_by) or "–",
                    f"{m.share:.2f}",
                    f"{m.level_db:.0f}",
                    "–" if math.isnan(m.sweep_rate) else f"{m.sweep_rate:.3g}",
                    ", ".join(f"{v:.0f}" for v in m.overlapped_by) or "–",
                    f"{m.identified_freq_hz:.1f}" if ident else "–",
                    f"{100 * m.freq_error:+.2f}" if ident else "–",
                    f"{100 * m.damping_error:+.1f}" if ident else "–",
                    "–" if math.isnan(m.mac) else f"{m.mac:.2f}",
                ]
            )
    return rows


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
