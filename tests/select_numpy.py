"""NumPy reference of gearoma's stabilization labels and automatic selection (the Python implementation the core
replaced, kept as the "same algorithm" baseline of bench_modal and as the oracle of test_modal_select.py).

It reads a `gearoma.Stabilization`'s per-order poles, shapes, participation and data spans and returns what the
core's selection returns: per mode the median frequency [Hz] and damping, their spreads and the cluster size.
"""

from __future__ import annotations

import statistics

import numpy as np


def _mac_columns(a, b):
    num = np.abs(np.sum(a.conj() * b, axis=0)) ** 2
    den = np.sum(np.abs(a) ** 2, axis=0) * np.sum(np.abs(b) ** 2, axis=0)
    return np.divide(num, den, out=np.zeros_like(num), where=den > 0)


class Reference:
    """The selection of one diagram: `poles`, `vectors` (shapes, or participation without shapes) per order and
    the (low, high) Hz span of the data behind each shape row (None for a single span)."""

    def __init__(self, st):
        self.poles = list(st._poles)
        self.vectors = [s if s.shape[0] > 0 else p for s, p in zip(st._shapes, st._participation)]
        self.spans = None
        data = st._data
        if data:
            lo = np.concatenate([np.full(h.shape[0], f.min()) for f, h in data])
            hi = np.concatenate([np.full(h.shape[0], f.max()) for f, h in data])
            self.spans = (lo, hi)
        self.n_orders = len(self.poles)

    def vector_mac(self, v, w, f_hz):
        out = _mac_columns(v, w)
        if self.spans is None or v.shape[0] != self.spans[0].size:
            return out
        cover = (self.spans[0][:, None] <= f_hz[None, :]) & (f_hz[None, :] <= self.spans[1][:, None])
        for i in np.flatnonzero(~cover.all(axis=0) & cover.any(axis=0)):
            r = cover[:, i]
            out[i] = _mac_columns(v[r, i : i + 1], w[r, i : i + 1])[0]
        return out

    def labels(self, tol_freq=0.01, tol_damping=0.05, tol_mac=0.02, levels=1):
        out = []
        for k, p in enumerate(self.poles):
            lab = np.full(p.size, "o", dtype="<U1")
            if k < levels or p.size == 0:
                out.append(lab)
                continue
            ok_f, ok_d, ok_v = (np.ones(p.size, bool) for _ in range(3))
            f, z, v = np.abs(p), -p.real / np.abs(p), self.vectors[k]
            for lvl in range(1, levels + 1):
                q = self.poles[k - lvl]
                if q.size == 0:
                    ok_f[:] = False
                    continue
                fq, zq, vq = np.abs(q), -q.real / np.abs(q), self.vectors[k - lvl]
                j = np.argmin(np.abs(f[:, None] - fq[None, :]), axis=1)
                ok_f &= np.abs(f - fq[j]) <= tol_freq * fq[j]
                ok_d &= np.abs(z - zq[j]) <= tol_damping * zq[j]
                m = self.vector_mac(v, vq[:, j], f / (2 * np.pi)) if v.shape[0] else np.ones(p.size)
                ok_v &= 1 - m <= tol_mac
            lab[ok_f] = "f"
            lab[ok_f & ok_d] = "d"
            lab[ok_f & ok_v] = "v"
            lab[ok_f & ok_d & ok_v] = "s"
            out.append(lab)
        return out

    def _one_per_order(self, rows):
        fm = np.median([abs(self.poles[k][i]) for k, i in rows])
        best: dict[int, tuple[int, int]] = {}
        for k, i in rows:
            if k not in best or abs(abs(self.poles[k][i]) - fm) < abs(abs(self.poles[best[k][0]][best[k][1]]) - fm):
                best[k] = (k, i)
        return [best[k] for k in sorted(best)]

    @staticmethod
    def _merge_fragments(clusters, moduli, tol_freq):
        """Clusters within tol_freq of each other's median |λ| that share no order merge, nearest first."""
        while True:
            med = [statistics.median(fs) for fs in moduli]
            by = sorted(range(len(clusters)), key=lambda c: (med[c], c))  # neighbours within tol_freq only
            best = None
            for i, x in enumerate(by):
                for y in by[i + 1 :]:
                    gap = (med[y] - med[x]) / med[y]
                    if gap > tol_freq:
                        break
                    a, b = min(x, y), max(x, y)
                    if best is None or (gap, a, b) < best:
                        if not {k for k, _ in clusters[a]} & {k for k, _ in clusters[b]}:
                            best = (gap, a, b)
            if best is None:
                return
            _, a, b = best
            clusters[a] += clusters.pop(b)
            moduli[a] = sorted(moduli[a] + moduli.pop(b))

    def clusters(self, labels, tol_freq, tol_mac, min_fraction):
        rows = [(k, i) for k, lab in enumerate(labels) for i in np.flatnonzero(lab == "s")]
        rows.sort(key=lambda r: abs(self.poles[r[0]][r[1]]))
        clusters: list[list] = []
        moduli: list[list] = []
        for r in rows:
            f = abs(self.poles[r[0]][r[1]])
            v = self.vectors[r[0]][:, r[1]][:, None]
            for c, fs in list(zip(clusters[-3:], moduli[-3:]))[::-1]:
                fm = statistics.median(fs)
                if abs(f - fm) > tol_freq * fm:
                    continue
                last = self.vectors[c[-1][0]][:, c[-1][1]][:, None]
                if v.size and self.vector_mac(v, last, np.array([f / (2 * np.pi)]))[0] < 1 - 5 * tol_mac:
                    continue
                c.append(r)
                fs.append(f)
                break
            else:
                clusters.append([r])
                moduli.append([f])
        self._merge_fragments(clusters, moduli, tol_freq)
        need = max(3, int(np.ceil(min_fraction * self.n_orders)))
        kept = [self._one_per_order(c) for c in clusters]
        return [c for c in kept if len(c) >= need]

    def select(self, tol_freq=0.01, tol_damping=0.05, tol_mac=0.02, levels=1, min_fraction=0.3):
        """(freq_hz, damping, spread_freq_hz, spread_damping, cluster_size), by ascending frequency."""
        labels = self.labels(tol_freq, tol_damping, tol_mac, levels)
        rows = []
        for c in self.clusters(labels, tol_freq, tol_mac, min_fraction):
            lam = np.array([self.poles[k][i] for k, i in c])
            f, z = np.abs(lam) / (2 * np.pi), -lam.real / np.abs(lam)
            rows.append((np.median(f), np.median(z), np.std(f), np.std(z), len(c)))
        rows.sort()
        return tuple(np.array([r[i] for r in rows]) for i in range(5))
