//! Checks of the interface the simulator relies on, and docs/model.md §8 oracles O4/O5 on the Rust core (the Python
//! suite checks O1, O3, O10 and the error paths through the bindings).

use super::*;
use nalgebra::DMatrix;

fn paper() -> Bench {
    Bench::paper(200.0, false).unwrap()
}

fn rel_max(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max() / b.abs().max()
}

#[test]
fn the_model_can_be_shared_across_threads() {
    fn shareable<T: Clone + Send + Sync>() {}
    shareable::<Bench>();
    shareable::<MeshSchedule>();
    shareable::<Stage>();
}

#[test]
fn k_mean_is_k_fixed_plus_the_low_rank_mesh_part_and_exactly_symmetric() {
    let b = paper();
    let (k, v) = (b.k_mean(), b.mesh_vectors());
    assert_eq!((b.n_dof(), b.n_mesh()), (72, 12));
    assert_eq!(v.shape(), (72, 12));
    let low_rank = b.k_fixed() + &v * DMatrix::from_diagonal(&b.mean_mesh_stiffness()) * v.transpose();
    assert!(rel_max(&k, &low_rank) < 1e-14);
    assert_eq!(k, k.transpose());
    assert_eq!(b.k_fixed(), b.k_fixed().transpose());
    // Spur meshes at mid-face: nothing couples (x, y, θz) to (z, θx, θy).
    for i in 0..72 {
        for j in 0..72 {
            if (i % 6 == 0 || i % 6 == 1 || i % 6 == 5) != (j % 6 == 0 || j % 6 == 1 || j % 6 == 5) {
                assert_eq!(k[(i, j)], 0.0, "{} / {}", b.dof_labels()[i], b.dof_labels()[j]);
            }
        }
    }
    let (alpha, beta) = b.rayleigh();
    assert!(rel_max(&b.damping().unwrap(), &(b.mass() * alpha + k * beta)) < 1e-15);
}

#[test]
fn labels_follow_the_global_index_of_the_spec() {
    // Global index = 36·stage + 6·body + dof, bodies carrier, ring, sun, planets.
    let b = paper();
    assert_eq!(b.dof_index("T.ring.rot_z").unwrap(), 36 + 6 + 5);
    assert_eq!(b.dof_index("R.planet2.x").unwrap(), 6 * 4);
    assert_eq!(b.mesh_labels()[0], "R.sun-planet1");
    assert_eq!(b.mesh_labels()[11], "T.ring-planet3");
    assert!(b
        .dof_index("T.ring.theta")
        .unwrap_err()
        .to_string()
        .starts_with("label:"));
}

#[test]
fn o4_static_load_sharing_at_200_nm() {
    let b = paper();
    let s = b.static_solution().unwrap();
    let p = &b.params().stages[0];
    let (t, rs, rr) = (200.0, p.r_base_sun, p.r_base_ring);
    for f in &s.mesh_force {
        assert!((f - t / (3.0 * rr)).abs() < 1e-6 * f, "{f}");
    }
    // The loop: the sun shaft carries T_L·r_s/r_r one way, the carrier tube T_L(1 + r_s/r_r) the other.
    assert!(
        (s.sun_shaft_torque - t * rs / rr).abs() < 1e-6 * 49.0,
        "{}",
        s.sun_shaft_torque
    );
    assert!(
        (s.carrier_shaft_torque + t * (1.0 + rs / rr)).abs() < 1e-6 * 249.0,
        "{}",
        s.carrier_shaft_torque
    );
    assert!((s.test_ring_torque - t).abs() < 1e-6 * t);
    assert!(
        (s.reaction_ring_rotation - 1.014e-3).abs() < 1e-6,
        "{}",
        s.reaction_ring_rotation
    );
    // The static deflection carries no rigid-mode component.
    let m = b.mass_diagonal();
    let phi = s.rigid_modes.column(0);
    let proj: f64 = (0..72).map(|i| phi[i] * m[i] * s.q[i]).sum();
    assert!(proj.abs() < 1e-12 * s.q.norm() * phi.norm() * m.max());
}

#[test]
fn o5_the_rigid_mode_spins_the_drive_line_with_the_planetary_ratio() {
    let b = paper();
    let s = b.static_solution().unwrap();
    assert_eq!(s.rigid_freq_hz.len(), 1);
    assert!((0.05..0.2).contains(&s.rigid_freq_hz[0]), "{:?}", s.rigid_freq_hz);
    let phi = s.rigid_modes.column(0);
    let p = &b.params().stages[0];
    let at = |l: &str| phi[b.dof_index(l).unwrap()];
    for stage in ["R", "T"] {
        let ratio = at(&format!("{stage}.sun.rot_z")) / at(&format!("{stage}.carrier.rot_z"));
        assert!((ratio - (1.0 + p.r_base_ring / p.r_base_sun)).abs() < 1e-6, "{ratio}");
    }
    // The reaction ring stays put up to the 1e-3 N·m/rad placeholders' pull against the 2e5 N·m/rad loop.
    assert!(at("R.ring.rot_z").abs() < 1e-6 * at("R.carrier.rot_z").abs());
}

#[test]
fn without_placeholders_k_has_exactly_the_drive_line_null_vector() {
    let zero = ParamValue::Real(0.0);
    let names = [
        "R.sun.k_rot_z",
        "R.carrier.k_rot_z",
        "R.ring.k_rot_z",
        "T.sun.k_rot_z",
        "T.carrier.k_rot_z",
    ];
    let b = paper()
        .with_params(&names.map(|n| (n.to_string(), zero.clone())))
        .unwrap();
    // Kinematic spin: carrier 1 rad, sun 1 + r_r/r_s, planets −(r_r − r_p)/r_p about their axes, and the planet
    // centres carried along the carrier: u = r_c θ_c t_n.
    let p = &b.params().stages[0];
    let mut q = nalgebra::DVector::zeros(72);
    for (stage, s) in ["R", "T"].iter().zip(&b.params().stages) {
        let set =
            |q: &mut nalgebra::DVector<f64>, l: &str, v: f64| q[b.dof_index(&format!("{stage}.{l}")).unwrap()] = v;
        set(&mut q, "carrier.rot_z", 1.0);
        set(&mut q, "sun.rot_z", 1.0 + p.r_base_ring / p.r_base_sun);
        for (n, psi) in s.planet_angles().iter().enumerate() {
            set(&mut q, &format!("planet{}.x", n + 1), -s.r_carrier * psi.sin());
            set(&mut q, &format!("planet{}.y", n + 1), s.r_carrier * psi.cos());
            set(
                &mut q,
                &format!("planet{}.rot_z", n + 1),
                -(p.r_base_ring - p.r_base_planet) / p.r_base_planet,
            );
        }
    }
    let k = b.k_mean();
    assert!((&k * &q).norm() < 1e-12 * k.norm() * q.norm());
    // ... and only that one: the next eigenvalue of M^{-1/2} K M^{-1/2} is far above round-off.
    let modes = b
        .modes(&ModalOptions {
            rigid_below_hz: 1.0,
            ..Default::default()
        })
        .unwrap();
    assert_eq!(modes.rigid_freq_hz.len(), 1);
    assert!(modes.rigid_freq_hz[0] < 1e-3 && modes.freq_hz[0] > 50.0);
}

#[test]
fn sequential_phasing_gives_parkers_selection_rule_on_the_stiffness() {
    // Sun meshes of stage R lag by Z_s(n−1)/3 cycles. Over one cycle sampled at a multiple of 3 points, Σ_n k_n has
    // only harmonics l ≡ 0 (mod 3) and Σ_n k_n e^{iψ_n} only l·Z_s ≡ ±1 (mod 3): exactly, in the DFT.
    let b = paper();
    let sched = b.mesh_schedule();
    let psi = b.params().stages[0].planet_angles();
    let m = 3 * 256;
    let mut k = vec![0.0; 12];
    let (mut sum, mut moment) = (vec![0.0; m], vec![(0.0, 0.0); m]);
    for i in 0..m {
        sched.k_point(i as f64 / m as f64, &mut k);
        for n in 0..3 {
            let kn = k[2 * n]; // sun mesh of planet n+1 of stage R
            sum[i] += kn;
            moment[i].0 += kn * psi[n].cos();
            moment[i].1 += kn * psi[n].sin();
        }
    }
    let dft = |x: &dyn Fn(usize) -> (f64, f64), l: usize| {
        let (mut re, mut im) = (0.0, 0.0);
        for i in 0..m {
            let a = -2.0 * std::f64::consts::PI * (l * i) as f64 / m as f64;
            let (xr, xi) = x(i);
            re += xr * a.cos() - xi * a.sin();
            im += xr * a.sin() + xi * a.cos();
        }
        (re * re + im * im).sqrt() / m as f64
    };
    let scale = 4.04e8;
    for l in 1..12 {
        let s = dft(&|i| (sum[i], 0.0), l);
        let mo = dft(&|i| moment[i], l);
        if l % 3 == 0 {
            assert!(s > 1e-3 * scale, "l = {l}");
        } else {
            assert!(s < 1e-12 * scale, "l = {l}: {s}");
        }
        // Σ_n e^{iψ_n} e^{−2πi l Z_s (n−1)/3} ≠ 0 only for l·Z_s ≡ 1 (mod 3): the positive-frequency part of the
        // translational selection rule l·Z_s ≡ ±1.
        if (l * 16) % 3 == 1 {
            assert!(mo > 1e-3 * scale, "l = {l}");
        } else {
            assert!(mo < 1e-12 * scale, "l = {l}: {mo}");
        }
    }
}

#[test]
fn named_overrides_round_trip_and_unknown_names_are_refused() {
    let b = paper().with_param("T.planet.k_rot_x", ParamValue::Real(5e9)).unwrap();
    let list = b.param_list();
    let get = |n: &str| list.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone()).unwrap();
    assert_eq!(get("T.planet.k_rot_x"), ParamValue::Real(5e9));
    assert_eq!(get("input_member"), ParamValue::Text("sun".into()));
    assert_eq!(get("R.n_planets"), ParamValue::Int(3));
    let e = b.with_param("T.planet.k_rotx", ParamValue::Real(1.0)).unwrap_err();
    assert!(e.to_string().starts_with("T.planet.k_rotx:"), "{e}");
    let e = b.with_param("mesh_wave", ParamValue::Text("sine".into())).unwrap_err();
    assert!(e.to_string().starts_with("mesh_wave:"), "{e}");
    let e = b.with_param("R.n_planets", ParamValue::Real(3.5)).unwrap_err();
    assert!(e.to_string().starts_with("R.n_planets:"), "{e}");
    // Every listed name can be written back with its own value.
    let again = b.with_params(&list).unwrap();
    assert_eq!(again.params(), b.params());
}

/// |l-th DFT coefficient over one mesh cycle of Σ_n k_n e^{iψ_n}| for the sun meshes of stage R, N/m, from the
/// waves' means over 768 cells (continuous in the mesh offsets, unlike point samples of the rectangular waves).
fn sun_mesh_moment(b: &Bench, l: usize) -> f64 {
    let sched = b.mesh_schedule();
    let psi = b.params().stages[0].planet_angles();
    let m = 3 * 256;
    let mut k = vec![0.0; b.n_mesh()];
    let (mut re, mut im) = (0.0, 0.0);
    for i in 0..m {
        sched.k_average(i as f64 / m as f64, (i + 1) as f64 / m as f64, &mut k);
        let a = -2.0 * std::f64::consts::PI * (l * i) as f64 / m as f64;
        for (n, p) in psi.iter().enumerate() {
            let kn = k[2 * n];
            let (xr, xi) = (kn * p.cos(), kn * p.sin());
            re += xr * a.cos() - xi * a.sin();
            im += xr * a.sin() + xi * a.cos();
        }
    }
    (re * re + im * im).sqrt() / m as f64
}

#[test]
fn a_planet_position_error_breaks_the_translational_selection_rule() {
    // l = 5: l·Z_s = 80 ≡ 2 (mod 3), so equally spaced planets cancel the positive-frequency moment (the ring
    // translation whirling the one way, seen at 5·GMF + c); planet 1 displaced by δ lets it through, to first order
    // in proportion to δ, and moves planet 1 alone.
    let scale = 4.04e8;
    let set = |d: f64| {
        paper()
            .with_param("R.planet_position_error", ParamValue::Real(d))
            .unwrap()
    };
    assert!(sun_mesh_moment(&paper(), 5) < 1e-12 * scale);
    let (small, double) = (sun_mesh_moment(&set(1e-4), 5), sun_mesh_moment(&set(2e-4), 5));
    assert!(small > 1e-4 * scale, "{small}");
    assert!((double / small - 2.0).abs() < 0.05, "{}", double / small);
    let (nominal, moved) = (
        paper().params().stages[0].planet_angles(),
        set(1e-4).params().stages[0].planet_angles(),
    );
    assert!((moved[0] - nominal[0] - 1e-4).abs() < 1e-15);
    assert_eq!(moved[1..], nominal[1..]);
    // Half the planet spacing or more is not a position error.
    assert!(paper()
        .with_param("R.planet_position_error", ParamValue::Real(1.1))
        .is_err());
}
