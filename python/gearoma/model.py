"""The bench model: the seed's two-stage back-to-back planetary gear (72 DOF) and single planetary stages.

Units are SI: m, kg, kg·m², N/m, N·m/rad, rad, N·m, Hz; mesh phases are in mesh cycles. DOF labels read
``"<stage>.<body>.<dof>"`` with stage ``R`` (reaction) or ``T`` (test), body ``carrier``, ``ring``, ``sun``,
``planet1``…, and dof ``x``, ``y``, ``z``, ``rot_x``, ``rot_y``, ``rot_z`` in the carrier-fixed frame (a single
stage drops the stage prefix). The specification is ``docs/model.md``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from . import _core
from ._validate import choice, flag, integer, real_array, real_scalar

__all__ = ["SEED_DAMPING", "Bench", "DampingLaw", "Modes", "Stage", "StaticState"]

KINDS = ("rotational", "translational", "planet", "axial", "tilting")


@dataclass(frozen=True)
class DampingLaw:
    """Modal damping ratio linear in the load, ζ(T) = zeta0 + zeta1·T (T in N·m; ratios, not %).

    Examples
    --------
    The seed's identified damping, 2.36 % + 0.50 % per 100 N·m:

    >>> import gearoma
    >>> round(100 * gearoma.SEED_DAMPING(200.0), 2), round(100 * gearoma.SEED_DAMPING(800.0), 2)  # %
    (3.36, 6.35)
    >>> law = gearoma.DampingLaw(zeta0=0.02, zeta1=1e-5)
    >>> round(law(400.0), 6)
    0.024
    """

    zeta0: float
    zeta1: float  # per N·m

    def __call__(self, load: float) -> float:
        return self.zeta0 + self.zeta1 * float(load)


#: The seed's identified damping as a law of load: the least-squares line through the means of Table 5 at
#: 200–800 N·m (3.36, 4.38, 5.29, 6.38 %), 2.36 % + 0.50 % per 100 N·m (docs/model.md §5.10).
SEED_DAMPING = DampingLaw(0.0236, 4.985e-5)


def _overrides(overrides: dict | None, kw: dict) -> list[tuple[str, int | float | str]]:
    """Named parameter values as (name, int | float | str) pairs; Rust checks names and ranges."""
    merged = {**(overrides or {}), **kw}
    out: list[tuple[str, int | float | str]] = []
    for name, value in merged.items():
        if not isinstance(name, str):
            raise TypeError(f"parameter names must be strings, got {name!r}")
        if isinstance(value, (bool, np.bool_)):
            raise TypeError(f"{name}: expected a number or a string, got a bool")
        if isinstance(value, (int, np.integer)):
            value = integer(value, name)  # a Python int beyond 64 bits is refused here, by name
        elif isinstance(value, np.floating):
            value = float(value)
        elif not isinstance(value, (int, float, str)):
            raise TypeError(f"{name}: expected a number or a string, got {type(value).__name__}")
        out.append((name, value))
    return out


def _modal_options(rigid_below_hz, multiplicity_tol) -> tuple[float, float]:
    return real_scalar(rigid_below_hz, "rigid_below_hz"), real_scalar(multiplicity_tol, "multiplicity_tol")


@dataclass(frozen=True, repr=False)
class Modes:
    """Natural modes at mean mesh stiffness, ascending in frequency (elastic modes; rigid ones apart).

    Attributes
    ----------
    freq_hz : ndarray, shape (n_modes,)
        Natural frequencies, Hz.
    shapes : ndarray, shape (n_dof, n_modes)
        Mass-normalised mode shapes (φᵀMφ = 1; m and rad per unit modal coordinate), largest entry positive.
        Inside a multiplet the basis is rotated so each shape has one symmetry class (and one stage) where it can.
    kind : ndarray of str, shape (n_modes,)
        Symmetry class: ``"rotational"``, ``"translational"``, ``"planet"`` (in-plane, Lin & Parker 1999) or
        ``"axial"``, ``"tilting"``, ``"planet"`` (out of plane); ``in_plane`` tells which family.
    in_plane : ndarray of bool, shape (n_modes,)
        True for modes in (x, y, rot_z), false for (z, rot_x, rot_y); the two families are uncoupled.
    multiplicity : ndarray of int, shape (n_modes,)
        Size of the multiplet (modes of one family within ``multiplicity_tol`` relative of each other).
    multiplet : ndarray of int, shape (n_modes,)
        Index of the multiplet each mode belongs to (0, 1, … in frequency order).
    strain_energy, kinetic_energy : ndarray, shape (n_groups, n_modes) and (n_bodies, n_modes)
        Shares (columns sum to 1) of modal strain energy per element group and of kinetic energy per body.
    strain_energy_names, kinetic_energy_names : tuple of str
        Row names: element groups (``"R.mesh.sun"``, ``"T.bearing.planets"``, ``"shaft.carrier"``…) and bodies.
    rigid_freq_hz : ndarray, shape (n_rigid,)
        Rigid-body modes (below ``rigid_below_hz``), Hz; ``rigid_shapes`` (n_dof, n_rigid) their shapes.
    dof_labels : tuple of str
        Row labels of ``shapes``.

    Examples
    --------
    The paper bench at 200 N·m: 71 elastic modes, the lowest the drive-line torsion at 80 Hz, and the test ring's
    translation a degenerate pair (three equally spaced planets). The shapes are mass-normalised and solve
    K̄φ = ω²Mφ:

    >>> import numpy as np
    >>> import gearoma
    >>> bench = gearoma.Bench.paper(200.0)
    >>> modes = bench.modes()
    >>> len(modes), round(float(modes.freq_hz[0]), 2), str(modes.kind[0])
    (71, 80.12, 'rotational')
    >>> [int(m) for m in modes.multiplicity[3:5]]
    [2, 2]
    >>> M, K, C = bench.matrices()
    >>> phi, omega = modes.shapes[:, 0], 2 * np.pi * modes.freq_hz[0]
    >>> round(float(phi @ M @ phi), 9)
    1.0
    >>> residual = K @ phi - omega**2 * (M @ phi)
    >>> bool(np.abs(residual).max() < 1e-6 * np.abs(K @ phi).max())
    True
    """

    freq_hz: np.ndarray
    shapes: np.ndarray
    kind: np.ndarray
    in_plane: np.ndarray
    multiplicity: np.ndarray
    multiplet: np.ndarray
    strain_energy: np.ndarray
    strain_energy_names: tuple
    kinetic_energy: np.ndarray
    kinetic_energy_names: tuple
    rigid_freq_hz: np.ndarray
    rigid_shapes: np.ndarray
    dof_labels: tuple

    @classmethod
    def _from_core(cls, m: _core.Modes) -> Modes:
        return cls(
            freq_hz=m.freq_hz,
            shapes=m.shapes,
            kind=np.array(m.kind, dtype=object),
            in_plane=m.in_plane,
            multiplicity=m.multiplicity,
            multiplet=m.multiplet,
            strain_energy=m.strain_energy,
            strain_energy_names=tuple(m.strain_energy_names),
            kinetic_energy=m.kinetic_energy,
            kinetic_energy_names=tuple(m.kinetic_energy_names),
            rigid_freq_hz=m.rigid_freq_hz,
            rigid_shapes=m.rigid_shapes,
            dof_labels=tuple(m.dof_labels),
        )

    def __len__(self) -> int:
        return self.freq_hz.size

    def __repr__(self) -> str:
        counts = ", ".join(f"{k} {int(np.sum(self.kind == k))}" for k in KINDS if np.any(self.kind == k))
        span = f"{self.freq_hz[0]:.1f}–{self.freq_hz[-1]:.1f} Hz" if len(self) else "none"
        rigid = ", ".join(f"{f:.3g}" for f in self.rigid_freq_hz)
        return f"Modes({len(self)} elastic, {span}; {counts}; rigid [{rigid}] Hz)"

    def multiplets(self, max_hz: float | None = None) -> list[np.ndarray]:
        """Mode indices of each multiplet, in frequency order (only those below `max_hz` Hz if given)."""
        groups = [np.flatnonzero(self.multiplet == i) for i in range(int(self.multiplet.max(initial=-1)) + 1)]
        if max_hz is not None:
            max_hz = real_scalar(max_hz, "max_hz")
            groups = [g for g in groups if self.freq_hz[g[0]] < max_hz]
        return groups

    def multiplet_freq_hz(self, max_hz: float | None = None) -> np.ndarray:
        """Frequency of each multiplet of :meth:`multiplets` (geometric mean of its members), Hz."""
        return np.array([np.exp(np.log(self.freq_hz[g]).mean()) for g in self.multiplets(max_hz)])

    def table(self, max_hz: float | None = None, *, shares: int = 3) -> str:
        """A plain-text table, one row per multiplet below `max_hz` Hz.

        Columns: frequency (Hz, mean over the multiplet), class(es), multiplicity, the `shares` largest
        strain-energy shares per element group and kinetic-energy shares per body (averaged over the multiplet,
        which makes them independent of the basis chosen inside a degenerate multiplet).
        """
        shares = integer(shares, "shares", minimum=1)

        def top(values: np.ndarray, names: tuple) -> str:
            order = np.argsort(values)[::-1][:shares]
            return ", ".join(f"{names[i]} {100 * values[i]:.0f}%" for i in order if values[i] >= 0.005)

        # Kinetic energy of the planets of a stage reads better summed ("R.planets").
        bodies = [re.sub(r"planet\d+$", "planets", n) for n in self.kinetic_energy_names]
        merged = tuple(dict.fromkeys(bodies))
        to_merged = np.zeros((len(merged), len(bodies)))
        to_merged[[merged.index(b) for b in bodies], range(len(bodies))] = 1.0
        rows = []
        for g in self.multiplets(max_hz):
            kinds = "+".join(dict.fromkeys(self.kind[g])) + ("" if self.in_plane[g[0]] else " (out of plane)")
            se = top(self.strain_energy[:, g].mean(axis=1), self.strain_energy_names)
            ke = top(to_merged @ self.kinetic_energy[:, g].mean(axis=1), merged)
            rows.append((f"{self.freq_hz[g].mean():.2f}", kinds, str(g.size), se, ke))
        head = ("f [Hz]", "class", "mult", "strain energy", "kinetic energy")
        widths = [max(len(r[i]) for r in [head, *rows]) for i in range(5)]
        align = [">", "<", ">", "<", "<"]
        fmt = lambda r: "  ".join(f"{c:{a}{w}}" for c, a, w in zip(r, align, widths)).rstrip()  # noqa: E731
        return "\n".join([fmt(head), "-" * len(fmt(head)), *map(fmt, rows)])

    def plot(self, ax=None, *, max_hz: float | None = None):
        """Frequency map by class: one marker per multiplet (size ∝ multiplicity), frequency on a log axis."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(8, 3))
        rows = {k: i for i, k in enumerate(KINDS)}
        last: dict[
            str, tuple[float, int]
        ] = {}  # per row: (frequency, offset) of the last label, to stagger labels of close multiplets
        for g in self.multiplets(max_hz):
            f = self.freq_hz[g].mean()
            for k in dict.fromkeys(self.kind[g]):
                marker = "o" if self.in_plane[g[0]] else "s"
                ax.scatter(f, rows[k], s=30 * g.size, marker=marker, color=f"C{rows[k]}", alpha=0.8)
                if g.size > 1:
                    f0, dy0 = last.get(k, (0.0, -8))
                    dy = -dy0 if f < 1.15 * f0 else 8  # close to the previous label: put it on the other side
                    last[k] = (f, dy)
                    ax.annotate(
                        f"×{g.size}",
                        (f, rows[k]),
                        textcoords="offset points",
                        xytext=(0, dy),
                        ha="center",
                        va="bottom" if dy > 0 else "top",
                        fontsize=7,
                    )
        ax.set_yticks(range(len(KINDS)), KINDS)
        ax.set_ylim(-0.7, len(KINDS) - 0.3)
        ax.set_xscale("log")
        ax.set_xlabel("natural frequency [Hz]")
        ax.set_title("modes by class (o in-plane, □ out of plane; size ∝ multiplicity)", fontsize=9)
        return ax


@dataclass(frozen=True, repr=False)
class StaticState:
    """Static deflection under the arm torque with the drive-line rigid mode removed (docs/model.md §5.9).

    Attributes
    ----------
    q : ndarray, shape (n_dof,)
        Static deflection, m and rad (rows as ``dof_labels``).
    mesh_force : ndarray, shape (n_mesh,)
        k̄_j v_jᵀq per mesh, N, positive when the loaded flank is compressed (rows as ``mesh_labels``).
    sun_shaft_torque, carrier_shaft_torque : float
        Twist torque k_tor(θ_T − θ_R) of the sun shaft and of the carrier tube, N·m. They have opposite signs:
        the sun shaft carries T_L·r_bs/r_br, the carrier tube −T_L(1 + r_bs/r_br).
    test_ring_torque : float
        Torque the test ring passes to the housing, k_θz·θ_z, N·m (= T_L in equilibrium).
    reaction_ring_rotation : float
        θ_z of the reaction ring, rad.
    rigid_freq_hz, rigid_modes : ndarray
        The removed rigid-body mode(s): frequency (Hz) and mass-normalised shape (n_dof, n_rigid).

    Examples
    --------
    At 200 N·m on the arm the fixed test ring passes the same torque to the housing:

    >>> import gearoma
    >>> state = gearoma.Bench.paper(200.0).static()
    >>> round(state.test_ring_torque, 3)
    200.0
    """

    q: np.ndarray
    mesh_force: np.ndarray
    sun_shaft_torque: float
    carrier_shaft_torque: float
    test_ring_torque: float
    reaction_ring_rotation: float
    rigid_freq_hz: np.ndarray
    rigid_modes: np.ndarray
    dof_labels: tuple
    mesh_labels: tuple

    def __repr__(self) -> str:
        return (
            f"StaticState(mesh force {self.mesh_force.min():.2f}–{self.mesh_force.max():.2f} N, "
            f"sun shaft {self.sun_shaft_torque:.2f} N·m, carrier shaft {self.carrier_shaft_torque:.2f} N·m, "
            f"test ring {self.test_ring_torque:.2f} N·m, reaction ring {self.reaction_ring_rotation:.4g} rad)"
        )

    def plot(self, ax=None):
        """Bar chart of the static mesh forces, N."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3))
        ax.bar(range(self.mesh_force.size), self.mesh_force)
        ax.set_xticks(range(self.mesh_force.size), self.mesh_labels, rotation=60, fontsize=7)
        ax.set_ylabel("static mesh force [N]")
        return ax


_Core = TypeVar("_Core", _core.Bench, _core.Stage)
_Model = TypeVar("_Model", bound="_Named")


class _Named(Generic[_Core]):
    """Named parameters of a model held in ``self._core`` (a ``_core.Bench`` or ``_core.Stage``)."""

    def __init__(self, core: _Core):
        self._core: _Core = core

    def with_params(self: _Model, overrides: dict | None = None, /, **kw) -> _Model:
        """A copy with named parameters replaced (a dict, keywords, or both); all are checked together."""
        return type(self)(self._core.with_params(_overrides(overrides, kw)))

    def params(self) -> dict:
        """Every named parameter and its value (SI units; see docs/model.md §3 and the module docstring)."""
        return dict(self._core.params())


class Bench(_Named[_core.Bench]):
    """The seed's two-stage back-to-back planetary bench: 12 rigid bodies × 6 DOF (docs/model.md).

    Build it with :meth:`Bench.paper`; change any named parameter with :meth:`with_params` (``params()`` lists
    the names). The model is immutable. ``Bench._core`` is the extension object the simulator uses.

    Examples
    --------
    >>> import gearoma
    >>> bench = gearoma.Bench.paper(200.0)
    >>> bench.n_dof, bench.dof_labels[0], bench.mesh_labels[0]
    (72, 'R.carrier.x', 'R.sun-planet1')
    >>> round(bench.gear_mesh_order(), 4)  # Z_r·Z_s/(Z_s + Z_r) per input revolution
    12.8395

    Halving the torsional stiffness of both shafts lowers the drive-line torsion mode, whose strain energy sits
    mostly in the shafts; the original model is unchanged:

    >>> names = ("sun_shaft.k_torsion", "carrier_shaft.k_torsion")
    >>> soft = bench.with_params({n: 0.5 * bench.params()[n] for n in names})
    >>> f0, f0_soft = bench.modes().freq_hz[0], soft.modes().freq_hz[0]
    >>> round(float(f0), 2), bool(f0_soft < f0)
    (80.12, True)
    """

    def __init__(self, core: _core.Bench):
        if not isinstance(core, _core.Bench):
            raise TypeError("Bench: build it with Bench.paper(...)")
        super().__init__(core)

    def __reduce__(self):
        """A bench pickles as its named parameters and damping model, a few kB (Dask tasks carry benches,
        docs/distributed.md); unpickling rebuilds the same model."""
        name, zeta = _core.bench_damping_model(self._core)
        return (_rebuild_bench, (self._core.params(), list(zeta) if name == "modal" else None))

    @classmethod
    def paper(
        cls,
        load: float = 200.0,
        *,
        extrapolate: bool = False,
        geometry: str = "table3",
        bearings: str | None = None,
        damping: str = "rayleigh",
        zeta=None,
        calibration=None,
        **overrides,
    ) -> Bench:
        """The paper preset (Tables 1–4 as read by docs/model.md §3) at arm torque `load`.

        Parameters
        ----------
        load : float
            Arm torque on the reaction ring T_L, N·m. Table 4 (reaction-ring mass and inertia, mean mesh
            stiffnesses, mean damping for the Rayleigh fit) is interpolated linearly at this load.
        extrapolate : bool
            Allow loads outside Table 4's 200–800 N·m (linear extrapolation of its end segments).
        geometry : str
            ``"table3"`` (base radii as printed, a′ = 81.676 mm) or ``"iso"`` (m·Z·cos 20°/2, a′ = 80 mm).
        bearings : {"linear", "hertz"}, optional
            Radial bearing stiffness: as given (Table 1), or Hertzian, k = k_ref·((F + F_pre)/(F_ref + F_pre))^e per
            bearing with F its static radial load, iterated with the statics (docs/model.md §3.6; parameters
            ``bearing_preload`` [N], ``bearing_reference_load`` [N·m] and ``<S>.<body>.hertz_exponent``). Default:
            linear, or the calibration's choice.
        damping : {"rayleigh", "modal"}
            Rayleigh C = αM + βK̄ fitted per load (docs/model.md §3.5), or modal damping with the ratios `zeta`
            (docs/model.md §5.10).
        zeta : float, sequence of float or callable, optional
            Modal damping ratios (fractions, not %): one for every mode, one per multiplet of :meth:`modes` in
            ascending order (higher multiplets take the last value), or a function of the load (N·m) returning
            either. Default :data:`SEED_DAMPING`, the seed's 2.36 % + 0.50 % per 100 N·m.
        calibration : str, Calibration or path, optional
            Scale the parameters by a calibration's factors (:class:`gearoma.Calibration`): ``"table5"`` is the
            package's fit to the seed's Table 5 (docs/calibration.md §6), a path reads a saved one. It also sets
            the options the calibration was made with (e.g. ``bearings="hertz"``); `overrides` apply afterwards.
        **overrides
            Named parameters to replace, e.g. ``input_member="carrier"``, ``mesh_wave="trapezoid"`` or, for dotted
            names, ``**{"T.planet.k_rot_x": 5e9}``. Overriding ``load`` afterwards changes only the torque; the
            mesh-wave pitch offsets (``R.pitch_offset_sun``…) are computed for the preset flanks (R +1, T −1) and
            stay as they are if a ``flank`` is overridden.

        Raises
        ------
        ValueError
            A load outside 200–800 N·m without `extrapolate`, an unknown preset or parameter name, or a parameter
            out of its domain (the message starts with the parameter's name).
        """
        load = real_scalar(load, "load")
        extrapolate = flag(extrapolate, "extrapolate")
        geometry = choice(geometry, "geometry")
        damping = choice(damping, "damping", ("rayleigh", "modal"))
        if damping == "rayleigh" and zeta is not None:
            raise ValueError("zeta: modal damping ratios need damping='modal'")
        if bearings is not None:
            overrides = {"bearings": choice(bearings, "bearings"), **overrides}
        if calibration is not None:
            from .calibration import Calibration

            cal = Calibration.load(calibration)
            bench = cal.bench(load, extrapolate=extrapolate, geometry=geometry)
            if overrides:
                bench = bench.with_params(overrides)
        else:
            bench = cls(_core.Bench.paper(load, extrapolate, geometry, _overrides(None, overrides)))
        if damping == "modal":
            bench = bench.with_damping(SEED_DAMPING if zeta is None else zeta, load=load)
        return bench

    def with_damping(self, zeta, *, load: float | None = None) -> Bench:
        """A copy with modal damping (docs/model.md §5.10): C = MΦ diag(2ζ_kω_k) ΦᵀM over the elastic modes.

        Parameters
        ----------
        zeta : float, sequence of float or callable
            One ratio for every mode; one per multiplet of :meth:`modes` in ascending order (higher multiplets take
            the last value); a callable of the load (N·m) returning either, such as a :class:`DampingLaw`; or
            ``None`` to return to Rayleigh damping.
        load : float, optional
            The load the law or callable is evaluated at, N·m (default: this bench's ``load``).
        """
        if zeta is None:
            return Bench(_core.bench_with_damping(self._core, None))
        at = self.params()["load"] if load is None else real_scalar(load, "load")
        if callable(zeta):
            zeta = zeta(at)
        values = real_array(np.atleast_1d(zeta), "zeta", ndim=(1,))
        return Bench(_core.bench_with_damping(self._core, [float(v) for v in values]))

    @property
    def damping_model(self) -> tuple[str, np.ndarray]:
        """``("rayleigh", [])`` or ``("modal", ζ per multiplet)``."""
        name, zeta = _core.bench_damping_model(self._core)
        return name, np.asarray(zeta, dtype=float)

    def damping_ratios(self) -> np.ndarray:
        """ζ of each elastic mode of :meth:`modes` under the damping model (Rayleigh: α/(2ω) + βω/2)."""
        return _core.bench_damping_ratios(self._core)

    def bearing_loads(self) -> dict:
        """Static radial load of every bearing with the Hertz law (empty when linear), by body (``"R.sun"``,
        ``"T.planet2"``…): dicts with ``exponent`` e, ``reference_force`` F_ref [N], ``force`` F [N] and
        ``scale`` k/k_ref = ((F + F_pre)/(F_ref + F_pre))^e (docs/model.md §3.6)."""
        return {
            body: {"exponent": e, "reference_force": f_ref, "force": f, "scale": k}
            for body, e, f_ref, f, k in _core.bench_bearing_loads(self._core)
        }

    def sensitivity(self, parameters, *, max_hz: float | None = None):
        """∂ln f_k/∂ln p of every multiplet k to named parameters or groups (docs/model.md §9.4).

        Analytic from the modal energies: ½(strain-energy share of the parameter's elements − kinetic-energy share
        of its inertias), summed over a group's members (one factor scales them all).

        Parameters
        ----------
        parameters : sequence of str or dict
            Parameter names of :meth:`params` (stiffnesses, masses, inertias, the Hertz law's ``hertz_exponent``,
            ``bearing_preload``, ``bearing_reference_load``), or ``{group: [names]}``.
        max_hz : float, optional
            Keep the multiplets below this frequency, Hz.

        Returns
        -------
        Sensitivity
        """
        from .sensitivity import sensitivity

        return sensitivity(self, parameters, max_hz=max_hz)

    def __repr__(self) -> str:
        p = self.params()
        return (
            f"Bench(load={p['load']:g} N·m, input_member={p['input_member']!r}, mesh_wave={p['mesh_wave']!r}, "
            f"{self.n_dof} DOF, {len(self.mesh_labels)} meshes)"
        )

    @property
    def n_dof(self) -> int:
        """Number of DOFs (72 for two 3-planet stages)."""
        return self._core.n_dof

    @property
    def dof_labels(self) -> tuple:
        """Label of each DOF, e.g. ``"T.ring.rot_z"``; index = 36·stage + 6·body + dof."""
        return tuple(self._core.dof_labels)

    @property
    def mesh_labels(self) -> tuple:
        """Label of each mesh in the column order of V: per stage, per planet, sun mesh then ring mesh."""
        return tuple(self._core.mesh_labels)

    def dof_index(self, label: str) -> int:
        """Index of the DOF called `label`."""
        if not isinstance(label, str):
            raise TypeError(f"label: expected a string, got {type(label).__name__}")
        return self._core.dof_index(label)

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, K̄, C) at mean mesh stiffness: kg/kg·m², N/m·N·m/rad, N·s/m; C = αM + βK̄ or the modal matrix."""
        return self._core.mass(), self._core.k_mean(), self._core.damping()

    def k_fixed(self) -> np.ndarray:
        """K_b + K_sh: bearings, planet bearings and shafts (no meshes)."""
        return self._core.k_fixed()

    def mesh_vectors(self) -> np.ndarray:
        """V, shape (n_dof, n_mesh): K(t) = K_fixed + V diag(k(t)) Vᵀ; v_jᵀq > 0 compresses the loaded flank."""
        return self._core.mesh_vectors()

    def mean_mesh_stiffness(self) -> np.ndarray:
        """k̄ per mesh, N/m."""
        return self._core.mean_mesh_stiffness()

    def load_vector(self) -> np.ndarray:
        """F: the arm torque T_L on the reaction ring's rot_z, N·m."""
        return self._core.load_vector()

    @property
    def rayleigh(self) -> tuple[float, float]:
        """(α [1/s], β [s]) of C = αM + βK̄."""
        return self._core.rayleigh()

    def static(self) -> StaticState:
        """Static state under the arm torque (mesh forces, shaft torques, ring reaction; rigid mode removed)."""
        s = self._core.static_solution()
        return StaticState(
            q=s.q,
            mesh_force=s.mesh_force,
            sun_shaft_torque=s.sun_shaft_torque,
            carrier_shaft_torque=s.carrier_shaft_torque,
            test_ring_torque=s.test_ring_torque,
            reaction_ring_rotation=s.reaction_ring_rotation,
            rigid_freq_hz=s.rigid_freq_hz,
            rigid_modes=s.rigid_modes,
            dof_labels=self.dof_labels,
            mesh_labels=self.mesh_labels,
        )

    def modes(self, *, rigid_below_hz: float = 1.0, multiplicity_tol: float = 1e-7) -> Modes:
        """Natural modes at mean mesh stiffness (generalized symmetric eigenproblem, classified by symmetry).

        Parameters
        ----------
        rigid_below_hz : float
            Modes below this frequency (Hz) are rigid-body modes, reported in ``Modes.rigid_freq_hz``.
        multiplicity_tol : float
            Relative frequency gap within which neighbouring modes of one family form a multiplet.
        """
        return Modes._from_core(self._core.modes(*_modal_options(rigid_below_hz, multiplicity_tol)))

    def gear_mesh_order(self, reference: str = "input") -> float:
        """Mesh cycles per revolution of the `reference` shaft (``"input"``, ``"sun"`` or ``"carrier"``)."""
        return self._core.gear_mesh_order(choice(reference, "reference"))

    def orders(self, reference: str = "input") -> dict:
        """Characteristic orders (docs/model.md §6.1) per revolution of `reference`, as magnitudes.

        Keys: ``sun``, ``carrier``, ``planet_pass`` (N f_c), ``planet_spin`` (relative to the carrier, f_m/Z_p),
        ``planet_absolute``, ``gmf``, ``5gmf`` and its fixed-frame sidebands ``5gmf-carrier``, ``5gmf+carrier``.
        """
        return dict(self._core.orders(choice(reference, "reference")))

    def kinematics(self) -> dict:
        """Signed revolutions of ``sun``, ``carrier``, ``ring``, ``planet`` per input revolution, and ``mesh``:
        mesh cycles per input revolution (φ_m = mesh · θ_in, θ_in in revolutions)."""
        return dict(self._core.kinematics())

    def mesh_stiffness(self, phi, *, width: float = 0.0) -> np.ndarray:
        """Mesh stiffness k_j(φ) of every mesh, N/m, shape (n_mesh, len(phi)).

        Parameters
        ----------
        phi : array_like, shape (n,)
            Nominal mesh phase φ_m, mesh cycles (φ_m = ``kinematics()["mesh"]`` × input revolutions).
        width : float
            0 for point values; otherwise the exact mean over [φ − width/2, φ + width/2] (mesh cycles), the
            step-centred average of docs/model.md §6.5.
        """
        return self._core.mesh_stiffness(real_array(phi, "phi", ndim=(1,)), real_scalar(width, "width"))

    def mesh_stiffness_min(self) -> np.ndarray:
        """Per-mesh minimum of k_j over a mesh cycle, N/m (the Woodbury base of the integrator)."""
        return self._core.mesh_stiffness_min()


def _rebuild_bench(params: list, zeta: list[float] | None) -> Bench:
    """The bench of `params` (every named parameter, as ``_core.Bench.params()`` lists them) and modal `zeta`."""
    core = _core.Bench.paper(200.0, False, "table3", []).with_params(params)
    return Bench(core if zeta is None else _core.bench_with_damping(core, zeta))


class Stage(_Named[_core.Stage]):
    """One spur planetary stage: carrier, ring, sun and N equally spaced planets, 6 DOF per body.

    ``Stage(**params)`` starts from the paper's test stage T at 200 N·m (``Stage.paper("T")``) and replaces the
    named parameters (``params()`` lists them: ``n_planets``, ``z_sun``, ``r_base_sun``, ``pressure_angle_ring``,
    ``planet.mass``, ``sun.k_rot_z``, ``k_mesh_ring``, …).

    Examples
    --------
    Lin & Parker's (1999) example stage with four planets: its in-plane translational modes come in degenerate pairs.

    >>> import gearoma
    >>> stage = gearoma.Stage.lin_parker_1999(n_planets=4)
    >>> f = stage.modes(planar=True).freq_hz
    >>> round(float(f[0]), 1), round(float(f[1]), 1)
    (727.3, 727.3)
    """

    def __init__(self, _core_stage: _core.Stage | None = None, /, **params):
        core = _core_stage if _core_stage is not None else _core.Stage.paper("T", 200.0, False)
        if not isinstance(core, _core.Stage):
            raise TypeError("Stage: pass parameters by name")
        super().__init__(core.with_params(_overrides(None, params)) if params else core)

    @classmethod
    def lin_parker_1999(cls, n_planets: int = 4) -> Stage:
        """Lin & Parker (1999) Table 1 with `n_planets` planets (their Table 2 is the oracle of the planar modes)."""
        return cls(_core.Stage.lin_parker_1999(integer(n_planets, "n_planets")))

    @classmethod
    def paper(cls, stage: str = "T", load: float = 200.0, *, extrapolate: bool = False, **overrides) -> Stage:
        """Stage ``"R"`` (free ring, Table 4 masses) or ``"T"`` (ring fixed) of the paper's bench at `load` N·m."""
        core = _core.Stage.paper(choice(stage, "stage"), real_scalar(load, "load"), flag(extrapolate, "extrapolate"))
        return cls(core, **overrides)

    def __repr__(self) -> str:
        p = self.params()
        return f"Stage(n_planets={p['n_planets']}, z={p['z_sun']}/{p['z_planet']}/{p['z_ring']})"

    def dof_labels(self, planar: bool = False) -> tuple:
        """DOF labels (``"ring.rot_z"``…); with `planar`, only x, y, rot_z of each body (Lin–Parker form)."""
        return tuple(self._core.dof_labels(flag(planar, "planar")))

    def matrices(self, planar: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(M, K̄) in physical coordinates (m, rad; planet x, y in the carrier frame), meshes at mean stiffness."""
        return self._core.matrices(flag(planar, "planar"))

    def modes(self, planar: bool = False, *, rigid_below_hz: float = 1.0, multiplicity_tol: float = 1e-7) -> Modes:
        """Natural modes; `planar` restricts to the in-plane DOFs (the Lin–Parker model)."""
        opts = _modal_options(rigid_below_hz, multiplicity_tol)
        return Modes._from_core(self._core.modes(flag(planar, "planar"), *opts))
