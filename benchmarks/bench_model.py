"""The bench model: eigen-analysis, static state and mesh-stiffness schedule vs NumPy/SciPy on the same inputs."""

import numpy as np
import scipy.linalg as sl

import gearoma

NAME = "Bench model (72 DOF): modes, static state, mesh stiffness"


def _numpy_modes(K, M):
    """The same route as gearoma: M^{-1/2} K M^{-1/2} and a symmetric eigen-solver."""
    s = 1 / np.sqrt(np.diag(M))
    lam, y = np.linalg.eigh(K * s[:, None] * s[None, :])
    return np.sqrt(np.abs(lam)) / (2 * np.pi), y * s[:, None]


def _scipy_static(K, M, F):
    """docs/model.md §5.9 in SciPy: the rigid mode φ₀ (lowest eigenpair), then (K + c Mφ₀φ₀ᵀM) q = F − Mφ₀(φ₀ᵀF)."""
    _, vec = sl.eigh(K, M, subset_by_index=[0, 0])
    phi0 = vec[:, 0]
    m_phi = M @ phi0
    c = np.trace(K) / np.trace(M)
    q = sl.cho_solve(sl.cho_factor(K + c * np.outer(m_phi, m_phi)), F - m_phi * (phi0 @ F))
    return q - phi0 * (m_phi @ q)


def _numpy_mesh_average(params, phi, width):
    """Step-centred average of the rectangular waves (docs/model.md §6.3–6.5), all meshes at once by broadcasting:
    k_lo·(1 + (r − 1)·(C(b) − C(a))/(b − a)) with C(x) = ⌊x⌋d + min(frac x, d)."""
    p, r = params, params["stiffness_ratio"]
    k_lo, duty, offset = [], [], []
    for s in "RT":
        big_n = p[f"{s}.n_planets"]
        for n in range(big_n):
            lags = {"sun": p[f"{s}.z_sun"] * n / big_n, "ring": -p[f"{s}.z_ring"] * n / big_n + p["gamma_rs"]}
            for gear, lag in lags.items():
                d = p[f"{s}.contact_ratio_{gear}"] % 1.0
                duty.append(d)
                k_lo.append(p[f"{s}.k_mesh_{gear}"] / (1 + d * (r - 1)))
                offset.append(p[f"{s}.pitch_offset_{gear}"] + p[f"{s}.mesh_clocking"] - lag)
    k_lo, duty, offset = (np.array(v)[:, None] for v in (k_lo, duty, offset))
    a = phi[None, :] + offset - width / 2
    b = a + width
    base = np.floor(a)
    a, b = a - base, b - base

    def cumulative(x):
        return np.floor(x) * duty + np.minimum(x % 1.0, duty)

    return k_lo * (1 + (r - 1) * (cumulative(b) - cumulative(a)) / width)


def run(h):
    bench = gearoma.Bench.paper(200.0)
    M, K, _ = bench.matrices()

    case = "modes at mean stiffness"
    ours = bench.modes()
    ref = np.sqrt(sl.eigh(K, M, eigvals_only=True)) / (2 * np.pi)
    h.time(case, "scipy.linalg.eigh(K, M)", lambda: sl.eigh(K, M))
    h.time(case, "numpy eigh of M^-1/2 K M^-1/2", lambda: _numpy_modes(K, M), baseline="scipy.linalg.eigh(K, M)")
    h.time(
        case,
        "gearoma Bench.modes()",
        bench.modes,
        baseline="scipy.linalg.eigh(K, M)",
        extra="includes symmetry classes, multiplets, energy shares",
    )
    h.note(f"modes: max |f − f_scipy| / f over the 71 elastic modes = {np.max(np.abs(ours.freq_hz / ref[1:] - 1)):.1e}")

    case = "static state (rigid mode removed)"
    st = bench.static()
    F = bench.load_vector()
    q_ref = _scipy_static(K, M, F)
    h.time(case, "scipy eigh (lowest pair) + cho_solve", lambda: _scipy_static(K, M, F))
    h.time(case, "gearoma Bench.static()", bench.static, baseline="scipy eigh (lowest pair) + cho_solve")
    force_ref = bench.mean_mesh_stiffness() * (bench.mesh_vectors().T @ q_ref)
    h.note(f"static: max relative mesh-force difference to SciPy = {np.max(np.abs(st.mesh_force / force_ref - 1)):.1e}")

    case = "mesh stiffness, 1e5 step averages × 12 meshes"
    phi = np.linspace(0.0, 2000.0, 100_000)
    width = 0.005
    k_ours = bench.mesh_stiffness(phi, width=width)
    params = bench.params()
    k_ref = _numpy_mesh_average(params, phi, width)
    h.time(case, "numpy closed form", lambda: _numpy_mesh_average(params, phi, width))
    h.time(
        case,
        "gearoma Bench.mesh_stiffness",
        lambda: bench.mesh_stiffness(phi, width=width),
        baseline="numpy closed form",
    )
    h.note(f"mesh stiffness: max |k − k_numpy| / k = {np.max(np.abs(k_ours / k_ref - 1)):.1e}")
