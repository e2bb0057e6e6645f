//! The model-updating pieces of the bench: Hertzian bearings against the static load path (docs/model.md §3.6),
//! the modal damping matrix (§5.10) and the energy sensitivities against central finite differences (§9.4).

use super::*;
use nalgebra::DMatrix;
use std::f64::consts::PI;

fn hertz(load: f64) -> Bench {
    Bench::paper(load, false)
        .unwrap()
        .with_params(&[("bearings".into(), ParamValue::Text("hertz".into()))])
        .unwrap()
}

fn planet_loads(b: &Bench) -> Vec<f64> {
    b.bearing_loads()
        .iter()
        .filter(|l| l.body.contains("planet"))
        .map(|l| l.force)
        .collect()
}

#[test]
fn planet_bearings_carry_the_mesh_forces_and_central_members_none() {
    // Each planet bearing balances its two mesh forces F_m = T_L/(N r_br) (534.62 N at 200 N·m), whose lines of
    // action lie at ψ − α_sp and ψ + α_rp: |F| = 2 F_m cos((α_sp + α_rp)/2) = 1.018 kN at 200 N·m and 4.072 kN
    // at 800 N·m (the scalar sum 2 F_m would be 1.07 and 4.28 kN).
    let p = &Bench::paper(200.0, false).unwrap().params().stages[0].clone();
    let half = (p.pressure_angle_sun + p.pressure_angle_ring) / 2.0;
    for load in [200.0, 800.0] {
        let b = hertz(load);
        let expect = 2.0 * load / (3.0 * p.r_base_ring) * half.cos();
        let f = planet_loads(&b);
        assert_eq!(f.len(), 6);
        for x in &f {
            assert!(
                (x / expect - 1.0).abs() < 1e-6,
                "{load} N·m: planet bearing {x} N, expected {expect}"
            );
        }
        for l in b.bearing_loads().iter().filter(|l| !l.body.contains("planet")) {
            assert!(l.force < 1e-6 * expect, "{}: {} N", l.body, l.force);
            assert!((l.scale - 1.0).abs() < 1e-10, "{}: {}", l.body, l.scale);
        }
    }
    // Linear in the load: the 800 N·m load is four times the 200 N·m one.
    let (a, b) = (planet_loads(&hertz(200.0)), planet_loads(&hertz(800.0)));
    assert!((b[0] / a[0] - 4.0).abs() < 1e-6, "{} {}", a[0], b[0]);
}

#[test]
fn hertz_stiffness_follows_the_law_and_equals_table1_at_the_reference_load() {
    let b = hertz(800.0);
    let p = &b.params().bearings;
    let pin = 1.1e8; // Table 1 planet radial stiffness
    for l in b.bearing_loads().iter().filter(|l| l.body.contains("planet")) {
        let expect = ((l.force + p.preload) / (l.reference_force + p.preload)).powf(1.0 / 3.0);
        assert!((l.scale - expect).abs() < 1e-14);
        assert!(l.scale > 1.5 && l.scale < 1.6, "{}", l.scale);
        assert!((b.assembly().springs[l.spring].k[0] - pin * l.scale).abs() < 1e-6);
    }
    // At the reference torque the Hertz bench is the linear one.
    let (h, lin) = (hertz(200.0), Bench::paper(200.0, false).unwrap());
    assert_eq!(h.k_mean(), lin.k_mean());
}

#[test]
fn a_zero_preload_with_hertz_bearings_is_refused() {
    let e = hertz(200.0)
        .with_params(&[("bearing_preload".into(), ParamValue::Real(0.0))])
        .unwrap_err();
    assert!(e.to_string().starts_with("bearing_preload:"), "{e}");
    let e = hertz(200.0)
        .with_params(&[("T.planet.hertz_exponent".into(), ParamValue::Real(1.5))])
        .unwrap_err();
    assert!(e.to_string().starts_with("T.planet.hertz_exponent:"), "{e}");
}

#[test]
fn modal_damping_is_diagonal_in_the_modes_with_the_requested_ratios() {
    let zeta = vec![0.02, 0.03, 0.05];
    let b = Bench::paper(400.0, false)
        .unwrap()
        .with_damping(Damping::Modal(zeta.clone()))
        .unwrap();
    let modes = b.modes(&ModalOptions::default()).unwrap();
    let c = b.damping().unwrap();
    assert_eq!(c, c.transpose());
    let phi = &modes.shapes;
    let modal: DMatrix<f64> = phi.transpose() * &c * phi;
    let ratios = b.damping_ratios(&modes);
    for k in 0..modes.freq_hz.len() {
        let w = 2.0 * PI * modes.freq_hz[k];
        let expect = zeta[modes.multiplet[k].min(2)];
        assert_eq!(ratios[k], expect);
        assert!((modal[(k, k)] / (2.0 * w) - expect).abs() < 1e-9 * expect.max(1.0) * w.max(1.0) / w);
        for j in 0..k {
            assert!(modal[(k, j)].abs() < 1e-9 * modal[(k, k)].abs().max(modal[(j, j)].abs()));
        }
    }
    // The rigid drive-line mode is undamped.
    let rigid = &modes.rigid_shapes;
    assert!((rigid.transpose() * &c * rigid).amax() < 1e-9 * c.amax());
}

/// ln f of every mode of `m`, ascending (a perturbation that breaks a symmetry splits a multiplet but keeps its
/// members next to each other).
fn sorted_log_freq(m: &Modes) -> Vec<f64> {
    let mut f: Vec<f64> = m.freq_hz.iter().map(|f| f.ln()).collect();
    f.sort_by(f64::total_cmp);
    f
}

fn check_against_finite_differences(bench: &Bench, names: &[&str]) {
    let opts = ModalOptions::default();
    let groups: Vec<Vec<String>> = names.iter().map(|n| vec![n.to_string()]).collect();
    let (modes, s) = bench.sensitivity(&groups, &opts).unwrap();
    let params = bench.param_list();
    let h = 1e-4;
    for (g, name) in names.iter().enumerate() {
        let value = match params.iter().find(|(n, _)| n == name).unwrap().1 {
            ParamValue::Real(v) => v,
            _ => unreachable!(),
        };
        let at = |x: f64| {
            let b = bench
                .with_params(&[(name.to_string(), ParamValue::Real(value * x.exp()))])
                .unwrap();
            sorted_log_freq(&b.modes(&opts).unwrap())
        };
        let (plus, minus) = (at(h), at(-h));
        // The modes are in multiplet order, each multiplet's members together and ascending in frequency.
        let n_multiplets = modes.multiplet.iter().max().unwrap() + 1;
        for j in
            (0..n_multiplets).filter(|&j| modes.freq_hz[modes.multiplet.iter().position(|&x| x == j).unwrap()] < 3000.0)
        {
            let members: Vec<usize> = (0..modes.freq_hz.len()).filter(|&k| modes.multiplet[k] == j).collect();
            let fd = members.iter().map(|&k| (plus[k] - minus[k]) / (2.0 * h)).sum::<f64>() / members.len() as f64;
            let analytic = members.iter().map(|&k| s[(k, g)]).sum::<f64>() / members.len() as f64;
            assert!(
                (analytic - fd).abs() < 1e-4,
                "{name}, multiplet {j}: analytic {analytic}, fd {fd}"
            );
        }
    }
}

#[test]
fn sensitivities_match_central_finite_differences() {
    let b = Bench::paper(200.0, false).unwrap();
    check_against_finite_differences(
        &b,
        &[
            "R.ring.k_x",
            "T.planet.k_y",
            "R.carrier.k_z",
            "T.ring.k_rot_x",
            "sun_shaft.k_torsion",
            "carrier_shaft.k_flex",
            "R.k_mesh_ring",
            "T.planet.mass",
            "R.ring.inertia",
            "T.sun.inertia_diametral",
        ],
    );
}

#[test]
fn sensitivities_on_hertz_bearings_include_the_law_parameters() {
    let b = hertz(800.0);
    check_against_finite_differences(
        &b,
        &[
            "T.planet.k_x",
            "R.planet.hertz_exponent",
            "bearing_preload",
            "bearing_reference_load",
        ],
    );
}

#[test]
fn sensitivities_sum_to_zero_under_a_uniform_scaling() {
    // Scaling every stiffness and every inertia by one factor leaves all frequencies unchanged: the group's
    // sensitivity is zero for every mode; all stiffnesses alone give +1/2, all inertias alone −1/2.
    let b = Bench::paper(600.0, false).unwrap();
    let all = b.param_list();
    let names =
        |f: &dyn Fn(&str) -> bool| -> Vec<String> { all.iter().map(|(n, _)| n.clone()).filter(|n| f(n)).collect() };
    let stiff = names(&|n| n.rsplit('.').next().unwrap().starts_with("k_"));
    let inertia = names(&|n| n.ends_with(".mass") || n.ends_with(".inertia") || n.ends_with(".inertia_diametral"));
    let (_, s) = b
        .sensitivity(&[stiff.clone(), inertia.clone()], &ModalOptions::default())
        .unwrap();
    for k in 0..s.nrows() {
        assert!((s[(k, 0)] - 0.5).abs() < 1e-9, "mode {k}: {}", s[(k, 0)]);
        assert!((s[(k, 1)] + 0.5).abs() < 1e-9, "mode {k}: {}", s[(k, 1)]);
    }
    let e = b
        .sensitivity(&[vec!["R.r_base_sun".into()]], &ModalOptions::default())
        .unwrap_err();
    assert!(e.to_string().starts_with("R.r_base_sun:"), "{e}");
    let e = b
        .sensitivity(&[vec!["R.ring.k_q".into()]], &ModalOptions::default())
        .unwrap_err();
    assert!(e.to_string().contains("unknown parameter"), "{e}");
}
