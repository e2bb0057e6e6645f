"""The model's validation oracles of docs/model.md §8: O1 and O10 (Lin & Parker 1999), O3 (symmetry classes of the
72-DOF bench), O4 (static load sharing) and O5 (the drive-line rigid mode)."""

from collections import Counter

import numpy as np
import pytest

import gearoma

# Lin & Parker (1999) Table 2, Hz (as listed in docs/model.md §8, O1). N = 5: the planet modes (×2) equal N = 4's.
LP_TABLE2 = {
    3: {
        "rotational": [0.0, 1475.7, 1930.3, 2658.3, 7462.8, 11775.3],
        "translational": [743.2, 1102.4, 1896.0, 2276.4, 6986.3, 9647.9],
        "planet": [],
    },
    4: {
        "rotational": [0.0, 1536.6, 1970.6, 2625.7, 7773.6, 13071.1],
        "translational": [727.0, 1091.0, 1892.8, 2342.5, 7189.9, 10437.6],
        "planet": [1808.2, 5963.8, 6981.7],
    },
    5: {"planet": [1808.2, 5963.8, 6981.7]},
}
MULTIPLICITY = {"rotational": 1, "translational": 2}


@pytest.mark.parametrize("n", [3, 4, 5])
def test_o1_lin_parker_table2(n):
    modes = gearoma.Stage.lin_parker_1999(n).modes(planar=True)
    # Sun and carrier are torsionally free (k_su = k_cu = 0): the 0 Hz rotational mode is the rigid one.
    assert modes.rigid_freq_hz.size == 1 and modes.rigid_freq_hz[0] < 1e-6
    assert modes.freq_hz.size + 1 == 3 * (n + 3)
    expected = dict(MULTIPLICITY, planet=n - 3)
    for kind, table in LP_TABLE2[n].items():
        ours = modes.freq_hz[modes.kind == kind]
        mult = modes.multiplicity[modes.kind == kind]
        assert np.all(mult == expected[kind]), (kind, mult)
        distinct = ours[:: expected[kind]] if ours.size else ours
        elastic = [f for f in table if f > 0]
        if n in (3, 4):  # the whole class is listed: nothing more, nothing less
            assert distinct.size == len(elastic), (kind, distinct)
        np.testing.assert_allclose(distinct[: len(elastic)], elastic, rtol=1e-3, err_msg=kind)
    # Every class of Lin & Parker: rotational ×1, translational ×2, planet ×(N − 3); N − 3 = 0 leaves none.
    assert Counter(modes.kind) == {"rotational": 5, "translational": 12, **({"planet": 3 * (n - 3)} if n > 3 else {})}


def lin_parker_closed_form(n, p):
    """K and M of Lin & Parker (1999) eq. (3)–(5) in their coordinates (x, y, u = rθ per central member; ζ, η, u per
    planet in its radial/tangential frame), built from the published blocks."""
    ks, kr, kp = p["k_mesh_sun"], p["k_mesh_ring"], p["planet.k_x"]
    a_s, a_r = p["pressure_angle_sun"], p["pressure_angle_ring"]
    size = 3 * (3 + n)
    K = np.zeros((size, size))
    c, r, s = slice(0, 3), slice(3, 6), slice(6, 9)
    for i in range(n):
        psi = 2 * np.pi * i / n
        q = slice(9 + 3 * i, 12 + 3 * i)
        sn, cn = np.sin(psi), np.cos(psi)
        ps, pr = psi - a_s, psi + a_r
        ss, cs, sr, cr = np.sin(ps), np.cos(ps), np.sin(pr), np.cos(pr)
        sa, ca, sb, cb = np.sin(a_s), np.cos(a_s), np.sin(a_r), np.cos(a_r)
        Kc1 = kp * np.array([[1, 0, -sn], [0, 1, cn], [-sn, cn, 1]])
        Kc2 = -kp * np.array([[cn, -sn, 0], [sn, cn, 0], [0, 1, 0]])
        Kc3 = kp * np.diag([1.0, 1.0, 0.0])
        Kr1 = kr * np.array([[sr**2, -sr * cr, -sr], [-sr * cr, cr**2, cr], [-sr, cr, 1]])
        Kr2 = kr * np.array([[-sr * sb, sr * cb, sr], [cr * sb, -cr * cb, -cr], [sb, -cb, -1]])
        Kr3 = kr * np.array([[sb**2, -sb * cb, -sb], [-sb * cb, cb**2, cb], [-sb, cb, 1]])
        Ks1 = ks * np.array([[ss**2, -ss * cs, -ss], [-ss * cs, cs**2, cs], [-ss, cs, 1]])
        Ks2 = ks * np.array([[ss * sa, ss * ca, -ss], [-cs * sa, -cs * ca, cs], [-sa, -ca, 1]])
        Ks3 = ks * np.array([[sa**2, sa * ca, -sa], [sa * ca, ca**2, -ca], [-sa, -ca, 1]])
        K[c, c] += Kc1
        K[c, q] += Kc2
        K[q, c] += Kc2.T
        K[r, r] += Kr1
        K[r, q] += Kr2
        K[q, r] += Kr2.T
        K[s, s] += Ks1
        K[s, q] += Ks2
        K[q, s] += Ks2.T
        K[q, q] += Kc3 + Kr3 + Ks3
    radius = {"carrier": p["r_carrier"], "ring": p["r_base_ring"], "sun": p["r_base_sun"], "planet": p["r_base_planet"]}
    for b, body in enumerate(["carrier", "ring", "sun"]):
        K[3 * b : 3 * b + 3, 3 * b : 3 * b + 3] += np.diag(
            [p[f"{body}.k_x"], p[f"{body}.k_y"], p[f"{body}.k_rot_z"] / radius[body] ** 2]
        )
    masses = []
    for body in ["carrier", "ring", "sun"] + ["planet"] * n:
        masses += [p[f"{body}.mass"]] * 2 + [p[f"{body}.inertia"] / radius[body] ** 2]
    return np.diag(masses), K


@pytest.mark.parametrize("n", [3, 4])
def test_o10_the_3d_primitives_restricted_to_the_plane_are_lin_parkers_blocks(n):
    stage = gearoma.Stage.lin_parker_1999(n)
    p = stage.params()
    M, K = stage.matrices(planar=True)
    # Our planar coordinates are (x, y, θz) per body with planet x, y in the carrier frame; T maps Lin–Parker's
    # (x, y, u) and (ζ, η, u) onto them: θ = u/r, planet (x, y) = ζ e_n + η t_n.
    T = np.zeros_like(M)
    radius = [p["r_carrier"], p["r_base_ring"], p["r_base_sun"]] + [p["r_base_planet"]] * n
    for b in range(3 + n):
        i = 3 * b
        if b < 3:
            T[i : i + 2, i : i + 2] = np.eye(2)
        else:
            psi = 2 * np.pi * (b - 3) / n
            T[i : i + 2, i : i + 2] = [[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]]
        T[i + 2, i + 2] = 1 / radius[b]
    M_lp, K_lp = lin_parker_closed_form(n, p)
    scale = np.abs(K_lp).max()
    np.testing.assert_allclose(T.T @ K @ T, K_lp, rtol=0, atol=1e-15 * scale * 8)
    np.testing.assert_allclose(T.T @ M @ T, M_lp, rtol=1e-15, atol=1e-15 * M_lp.max())


PAPER_LOADS = [200.0, 400.0, 600.0, 800.0]
VARIANTS = {
    "paper": {},
    "stage T clocked 0.37 rad": {"T.planet_clocking": 0.37},
    "both flanks +1": {"T.flank": 1},
    "flanks swapped": {"R.flank": -1, "T.flank": 1},
}


def stage_of(modes, i):
    """Stage holding (nearly) all kinetic energy of mode i, or None for a mode shared by both."""
    ke = modes.kinetic_energy[:, i]
    for s in "RT":
        if sum(e for e, n in zip(ke, modes.kinetic_energy_names) if n.startswith(s + ".")) > 1 - 1e-9:
            return s
    return None


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("load", PAPER_LOADS)
def test_o3_bench_class_structure(load, variant):
    modes = gearoma.Bench.paper(load, **VARIANTS[variant]).modes(multiplicity_tol=1e-7)
    assert modes.rigid_freq_hz.size == 1 and modes.freq_hz.size == 71
    groups = modes.multiplets()
    for g in groups:  # a multiplet is a true degeneracy, not a chain of close modes
        f = modes.freq_hz[g]
        assert (f.max() - f.min()) / f.min() < 1e-9
    inplane = [g for g in groups if modes.in_plane[g[0]]]
    # In plane: 12 simple (the rigid drive-line mode + 11 rotational) and 12 translational pairs; N = 3 leaves no
    # planet modes.
    assert Counter(g.size for g in inplane) == {1: 11, 2: 12}
    for g in inplane:
        assert set(modes.kind[g]) == {"rotational" if g.size == 1 else "translational"}
    # Out of plane: 12 axial modes and 12 tilting pairs by class. Where the two stages carry identical uncoupled
    # subsystems (shaft tilt stiffness 0; planet-only tilts never reach the carrier) their copies coincide: such
    # multiplets split into stage-pure modes, half in R and half in T.
    outplane = [g for g in groups if not modes.in_plane[g[0]]]
    kinds = Counter(k for g in outplane for k in modes.kind[g])
    assert kinds == {"axial": 12, "tilting": 24}
    for g in outplane:
        sym = sum(1 if k == "axial" else 2 for k in dict.fromkeys(modes.kind[g]))
        if g.size > sym:
            stages = Counter(stage_of(modes, i) for i in g)
            assert stages == {"R": g.size // 2, "T": g.size // 2}, (modes.freq_hz[g[0]], stages)
    # Isotropic planet tilt bearings: planet-only tilts of both stages merge at sqrt(k_tilt / I_d) (8-fold), and
    # the four sun tilts at sqrt(k_tilt,sun / I_d,sun).
    p = gearoma.Bench.paper(load).params()
    sizes = Counter(g.size for g in outplane)
    assert sizes == {1: 8, 2: 2, 4: 4, 8: 1}
    eight = next(g for g in outplane if g.size == 8)
    f_planet = np.sqrt(p["T.planet.k_rot_x"] / p["T.planet.inertia_diametral"]) / (2 * np.pi)
    np.testing.assert_allclose(modes.freq_hz[eight], f_planet, rtol=1e-12)
    f_sun = np.sqrt(p["T.sun.k_rot_x"] / p["T.sun.inertia_diametral"]) / (2 * np.pi)
    assert any(g.size == 4 and abs(modes.freq_hz[g[0]] / f_sun - 1) < 1e-12 for g in outplane)


def test_o3_anisotropic_planet_tilt_leaves_12_axial_and_12_tilting_pairs_per_stage_count():
    # docs/model.md §8: with k_φ ≠ k_ψ the accidental 4-fold planet clusters go; what remains coincident is only
    # the stage copies, so counted per stage the structure is 12 simple (axial) + 12 double (tilting).
    bench = gearoma.Bench.paper(200.0, **{"R.planet.k_rot_x": 5e9, "T.planet.k_rot_x": 5e9})
    modes = bench.modes()
    outplane = [g for g in modes.multiplets() if not modes.in_plane[g[0]]]
    per_stage = Counter()
    for g in outplane:
        kinds = set(modes.kind[g])
        assert len(kinds) == 1
        sym = 1 if kinds == {"axial"} else 2
        copies = g.size // sym
        assert g.size % sym == 0 and copies in (1, 2)
        if copies == 2:
            assert Counter(stage_of(modes, i) for i in g) == {"R": sym, "T": sym}
        per_stage[(kinds.pop(), sym)] += copies
    assert per_stage == {("axial", 1): 12, ("tilting", 2): 12}


def test_o4_static_load_sharing_at_200_nm():
    bench = gearoma.Bench.paper(200.0)
    p = bench.params()
    st = bench.static()
    t_l, rs, rr = 200.0, p["R.r_base_sun"], p["R.r_base_ring"]
    np.testing.assert_allclose(st.mesh_force, t_l / (3 * rr), rtol=1e-6)
    assert st.mesh_force[0] == pytest.approx(534.62, abs=0.01)
    # docs/model.md §5.8: sun shaft T_L·r_bs/r_br, carrier tube T_L(1 + r_bs/r_br) the other way round, test ring T_L.
    assert st.sun_shaft_torque == pytest.approx(t_l * rs / rr, rel=1e-6)
    assert st.carrier_shaft_torque == pytest.approx(-t_l * (1 + rs / rr), rel=1e-6)
    assert st.test_ring_torque == pytest.approx(t_l, rel=1e-6)
    # Reaction-ring rotation 1.014e-3 rad: the loop stiffness 1.97e5 N·m/rad.
    assert st.reaction_ring_rotation == pytest.approx(1.014e-3, rel=1e-3)
    # The deflection is an equilibrium: K q = F up to the placeholder torques on the rigid mode.
    _M, K, _ = bench.matrices()
    F = bench.load_vector()
    residual = K @ st.q - F
    assert np.abs(residual).max() < 1e-6 * t_l


def test_o4_mesh_forces_scale_linearly_with_load():
    a = gearoma.Bench.paper(200.0)
    b = a.with_params(load=500.0)  # the torque only: Table 4 stays at 200 N·m
    np.testing.assert_allclose(b.static().mesh_force, 2.5 * a.static().mesh_force, rtol=1e-9)


def test_o5_rigid_mode_ratio_and_frequency():
    bench = gearoma.Bench.paper(200.0)
    modes = bench.modes()
    p = bench.params()
    assert modes.rigid_freq_hz.size == 1
    assert 0.05 < modes.rigid_freq_hz[0] < 0.2
    phi = modes.rigid_shapes[:, 0]
    at = {label: phi[i] for i, label in enumerate(bench.dof_labels)}
    for s in "RT":
        ratio = at[f"{s}.sun.rot_z"] / at[f"{s}.carrier.rot_z"]
        assert ratio == pytest.approx(1 + p[f"{s}.r_base_ring"] / p[f"{s}.r_base_sun"], rel=1e-7)
        assert ratio == pytest.approx(5.0619, abs=1e-4)
    assert abs(at["R.ring.rot_z"]) < 1e-6 * abs(at["R.carrier.rot_z"])
    # Mass-normalised, and the same mode the static solution removes.
    M, _, _ = bench.matrices()
    assert phi @ M @ phi == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(np.abs(bench.static().rigid_modes[:, 0]), np.abs(phi), atol=1e-9 * np.abs(phi).max())
