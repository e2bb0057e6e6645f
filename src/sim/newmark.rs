//! Newmark average acceleration (γ = ½, β = ¼) and HHT-α for M q̈ + C q̇ + (K₀ + V diag(k(t)) Vᵀ) q = F,
//! with a fixed step (docs/model.md §7.1).
//!
//! HHT-α (α ∈ [−⅓, 0], γ = ½ − α, β = (1 − α)²/4) weights the elastic and damping forces between the two
//! ends of the step: M q̈ₙ₊₁ + (1+α) C q̇ₙ₊₁ − α C q̇ₙ + (1+α) Kₙ₊₁ qₙ₊₁ − α Kₙ qₙ = F. With α = 0 it is the
//! trapezoidal rule, which conserves energy of an undamped constant-K system exactly.
//!
//! The integrator advances the motion p = q − q_s about a static deflection q_s: M p̈ + C ṗ + K(t) p =
//! F − K(t) q_s, an exact rewriting whose load is cheap (K(t) q_s = K_ref q_s + V((k − k_ref) ⊙ Vᵀq_s)).
//! Round-off then scales with the vibration, not with the static deflection it rides on: solvers that
//! differ in their last bits agree on the response to ~1e-15 of |q| per step instead of ~1e-15 of |q_s|.

use crate::error::{Error, Result};
use crate::sim::dense::Factor;
use crate::sim::operator::Operator;
use crate::sim::solver::{SolverKind, StepSolver};
use crate::sim::system::LinearSystem;
use nalgebra::DVector;

/// Newmark parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scheme {
    pub dt: f64,
    pub gamma: f64,
    pub beta: f64,
    /// HHT α (0 for plain Newmark).
    pub alpha: f64,
}

impl Scheme {
    /// Average acceleration (γ = ½, β = ¼) for α = 0, HHT-α otherwise; α ∈ [−⅓, 0].
    pub fn new(dt: f64, alpha: f64) -> Result<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::arg("fs", format!("the step must be finite and > 0 s, got {dt}")));
        }
        if !(alpha.is_finite() && (-1.0 / 3.0..=0.0).contains(&alpha)) {
            return Err(Error::arg("hht_alpha", format!("must be in [-1/3, 0], got {alpha}")));
        }
        Ok(Scheme {
            dt,
            gamma: 0.5 - alpha,
            beta: 0.25 * (1.0 - alpha).powi(2),
            alpha,
        })
    }

    /// Coefficient of M in K̂, 1/(βΔt²).
    fn a0(&self) -> f64 {
        1.0 / (self.beta * self.dt * self.dt)
    }

    /// Coefficient of C in K̂ (before the HHT weight), γ/(βΔt).
    fn a1(&self) -> f64 {
        self.gamma / (self.beta * self.dt)
    }
}

/// Where the state went wrong, for the caller to put a time on.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailure {
    /// A displacement became NaN or infinite; the first offending DOF.
    NonFinite { dof: usize },
    /// max |q| exceeded the divergence limit.
    Diverged { max_abs: f64, limit: f64 },
    /// The linear solve failed.
    Solver(Error),
}

/// How a step applies C.
#[derive(Debug)]
enum Damping {
    Matrix(Operator),
    /// C = αM + β(K₀ + V diag(k̄) Vᵀ): applied through K₀, M and V at a fraction of a dense product.
    Rayleigh {
        alpha: f64,
        beta: f64,
        k_mean: Vec<f64>,
        mass: Operator,
    },
}

/// The integrator's state (qₙ, q̇ₙ, q̈ₙ, kₙ) and its per-step machinery.
///
/// Each step solves for the acceleration, in the form Δ = βΔt² q̈ₙ₊₁ = K̂⁻¹ R with the predictors
/// p̃ = pₙ + Δt ṗₙ + (½ − β)Δt² p̈ₙ and ṽ = ṗₙ + (1 − γ)Δt p̈ₙ, then pₙ₊₁ = p̃ + Δ, ṗₙ₊₁ = ṽ + (γ/βΔt) Δ.
/// Algebraically this is the displacement form of §7.1; numerically a solve error enters p scaled by βΔt²
/// instead of being read as a velocity kick of 2δ/Δt, which the low modes would amplify by 2/(ωΔt).
#[derive(Debug)]
pub struct Newmark {
    scheme: Scheme,
    n: usize,
    k0: Operator,
    damping: Damping,
    v: Operator,
    solver: StepSolver,
    /// |q|∞ beyond which the run is declared divergent (∞: no limit).
    limit: f64,
    /// Static deflection q_s, its mesh deflections Vᵀq_s and F − (K₀ + V diag(k_ref) Vᵀ) q_s.
    offset: Vec<f64>,
    offset_mesh: Vec<f64>,
    residual: Vec<f64>,
    k_ref: Vec<f64>,
    /// The motion about the static deflection, p = q − q_s.
    p: Vec<f64>,
    /// Displacement q = q_s + p.
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub k: Vec<f64>,
    // Work buffers.
    p_pred: Vec<f64>,
    v_pred: Vec<f64>,
    args: Vec<f64>,
    rhs: Vec<f64>,
    ks: Vec<f64>,
    mesh: Vec<f64>,
    /// Vᵀp̃, Vᵀpₙ and Vᵀ of the damping argument.
    vp: Vec<f64>,
    vpn: Vec<f64>,
    vc: Vec<f64>,
}

impl Newmark {
    /// Start from q(0) = `q0`, q̇(0) = `v0` with mesh stiffness `k0` at t = 0; q̈(0) = M⁻¹(F − C q̇₀ − K(0) q₀).
    /// `k_min` are the per-mesh lower bounds (the Woodbury base); `offset` the static deflection q_s the
    /// motion is integrated about (any vector is exact; a good q_s keeps round-off small); `limit` the
    /// divergence bound on |q|∞.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        s: &LinearSystem,
        scheme: Scheme,
        kind: SolverKind,
        k_min: &[f64],
        q0: &[f64],
        v0: &[f64],
        k0: &[f64],
        offset: &[f64],
        limit: f64,
    ) -> Result<Self> {
        let (n, m) = (s.n_dof(), s.n_mesh());
        if q0.len() != n || v0.len() != n || offset.len() != n {
            return Err(Error::arg(
                "q0",
                format!(
                    "initial displacement, velocity and static deflection need {n} entries, got {}, {} and {}",
                    q0.len(),
                    v0.len(),
                    offset.len()
                ),
            ));
        }
        if k_min.len() != m || k0.len() != m {
            return Err(Error::arg(
                "mesh_vectors",
                format!("{m} mesh vectors but {} mesh stiffnesses", k_min.len()),
            ));
        }
        let wk = 1.0 + scheme.alpha;
        // K̂ = (1+α) K₀ + a0 M + (1+α) a1 C; the solver adds V diag((1+α) k) Vᵀ.
        let b = &s.stiffness * wk + &s.mass * scheme.a0() + &s.damping * (wk * scheme.a1());
        let base: Vec<f64> = k_min.iter().map(|k| wk * k).collect();
        let solver = StepSolver::new(kind, &b, &s.mesh_vectors, &base)?;
        // Initial acceleration from the equation of motion at t = 0.
        let mut force = s.load.clone()
            - &s.damping * DVector::from_column_slice(v0)
            - s.stiffness_at(k0) * DVector::from_column_slice(q0);
        let mass_factor = Factor::new(s.mass.clone()).ok_or_else(|| Error::arg("mass", "must be positive definite"))?;
        mass_factor.solve_in_place(force.as_mut_slice());
        let qs = DVector::from_column_slice(offset);
        let residual = &s.load - s.stiffness_at(k_min) * &qs;
        let offset_mesh = s.mesh_vectors.transpose() * &qs;
        let damping = match &s.rayleigh {
            Some(r) => Damping::Rayleigh {
                alpha: r.alpha,
                beta: r.beta,
                k_mean: r.k_mean.clone(),
                mass: Operator::new(&s.mass),
            },
            None => Damping::Matrix(Operator::new(&s.damping)),
        };
        Ok(Newmark {
            scheme,
            n,
            k0: Operator::new(&s.stiffness),
            damping,
            v: Operator::new(&s.mesh_vectors),
            solver,
            limit,
            offset: offset.to_vec(),
            offset_mesh: offset_mesh.as_slice().to_vec(),
            residual: residual.as_slice().to_vec(),
            k_ref: k_min.to_vec(),
            p: q0.iter().zip(offset).map(|(q, o)| q - o).collect(),
            q: q0.to_vec(),
            qd: v0.to_vec(),
            qdd: force.as_slice().to_vec(),
            k: k0.to_vec(),
            p_pred: vec![0.0; n],
            v_pred: vec![0.0; n],
            args: vec![0.0; 2 * n],
            vc: vec![0.0; m],
            rhs: vec![0.0; n],
            ks: vec![0.0; m],
            mesh: vec![0.0; m],
            vp: vec![0.0; m],
            vpn: vec![0.0; m],
        })
    }

    /// Number of factors the solver holds (diagnostics).
    pub fn n_factors(&self) -> usize {
        self.solver.n_factors()
    }

    /// Advance one step to tₙ₊₁ with mesh stiffness `k_next` = k(tₙ₊₁).
    pub fn step(&mut self, k_next: &[f64]) -> std::result::Result<(), StepFailure> {
        let sc = self.scheme;
        let (dt, gamma, beta, alpha) = (sc.dt, sc.gamma, sc.beta, sc.alpha);
        let wk = 1.0 + alpha;
        let n = self.n;
        let (cq, cv) = ((0.5 - beta) * dt * dt, (1.0 - gamma) * dt);
        for i in 0..n {
            let (p, v, a) = (self.p[i], self.qd[i], self.qdd[i]);
            let (pp, vp) = (p + dt * v + cq * a, v + cv * a);
            self.p_pred[i] = pp;
            self.v_pred[i] = vp;
            self.args[i] = -(wk * pp - alpha * p);
            self.args[n + i] = -(wk * vp - alpha * v);
        }
        // R = F_p(weighted) − K₀x − Cy − V z with x = (1+α)p̃ − α pₙ, y = (1+α)ṽ − α ṗₙ (args holds −x, −y) and
        // the mesh part z = ((1+α)kₙ₊₁ − α kₙ − k_ref) ⊙ Vᵀq_s + (1+α) kₙ₊₁ ⊙ Vᵀp̃ − α kₙ ⊙ Vᵀpₙ.
        self.rhs.copy_from_slice(&self.residual);
        let (ax, ay) = self.args.split_at_mut(n);
        match &self.damping {
            Damping::Matrix(c) => {
                self.k0.apply_add(ax, &mut self.rhs);
                c.apply_add(ay, &mut self.rhs);
            }
            Damping::Rayleigh {
                alpha: ra,
                beta: rb,
                mass,
                ..
            } => {
                // Cy = αMy + βK₀y + βV(k̄ ⊙ Vᵀy): fold βy into the K₀ product.
                self.v.apply_t(ay, &mut self.vc);
                ax.iter_mut().zip(ay.iter()).for_each(|(x, y)| *x += rb * y);
                self.k0.apply_add(ax, &mut self.rhs);
                ay.iter_mut().for_each(|y| *y *= ra);
                mass.apply_add(ay, &mut self.rhs);
            }
        }
        self.v.apply_t(&self.p_pred, &mut self.vp);
        if alpha != 0.0 {
            self.v.apply_t(&self.p, &mut self.vpn);
        }
        for (j, &kn) in k_next.iter().enumerate() {
            let kp = self.k[j];
            let mut z = (wk * kn - alpha * kp - self.k_ref[j]) * self.offset_mesh[j] + wk * kn * self.vp[j]
                - alpha * kp * self.vpn[j];
            if let Damping::Rayleigh { beta: rb, k_mean, .. } = &self.damping {
                z -= rb * k_mean[j] * self.vc[j];
            }
            self.mesh[j] = -z;
            self.ks[j] = wk * kn;
        }
        self.v.apply_add(&self.mesh, &mut self.rhs);
        self.solver
            .solve(&self.ks, &mut self.rhs)
            .map_err(StepFailure::Solver)?;
        // rhs now holds Δ = βΔt² p̈ₙ₊₁.
        let mut size = 0.0_f64;
        for i in 0..n {
            let q = self.offset[i] + self.p_pred[i] + self.rhs[i];
            if !q.is_finite() {
                return Err(StepFailure::NonFinite { dof: i });
            }
            size = size.max(q.abs());
        }
        if size > self.limit {
            return Err(StepFailure::Diverged {
                max_abs: size,
                limit: self.limit,
            });
        }
        let (ca, cvel) = (1.0 / (beta * dt * dt), gamma / (beta * dt));
        for i in 0..n {
            let d = self.rhs[i];
            self.p[i] = self.p_pred[i] + d;
            self.q[i] = self.offset[i] + self.p[i];
            self.qd[i] = self.v_pred[i] + cvel * d;
            self.qdd[i] = ca * d;
        }
        self.k.copy_from_slice(k_next);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::solver::tests::Lcg;
    use nalgebra::DMatrix;

    fn sdof(omega: f64, zeta: f64) -> LinearSystem {
        LinearSystem::new(
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 2.0 * zeta * omega),
            DMatrix::from_element(1, 1, omega * omega),
            DMatrix::zeros(1, 0),
            DVector::zeros(1),
        )
        .unwrap()
    }

    /// An integrator of a single-DOF oscillator from q = q0, q̇ = v0.
    fn sdof_integrator(omega: f64, dt: f64, alpha: f64, q0: f64, v0: f64, limit: f64) -> Newmark {
        let scheme = Scheme::new(dt, alpha).unwrap();
        Newmark::new(
            &sdof(omega, 0.0),
            scheme,
            SolverKind::Dense,
            &[],
            &[q0],
            &[v0],
            &[],
            &[0.0],
            limit,
        )
        .unwrap()
    }

    #[test]
    fn sdof_period_elongation_is_the_trapezoidal_rule_value() {
        // The trapezoidal rule maps ω to ω̃ with tan(ω̃Δt/2) = ωΔt/2: period error ≈ (ωΔt)²/12.
        let omega = 2.0 * std::f64::consts::PI * 10.0;
        for &steps_per_period in &[20.0, 40.0, 80.0] {
            let dt = 2.0 * std::f64::consts::PI / omega / steps_per_period;
            let mut nm = sdof_integrator(omega, dt, 0.0, 1.0, 0.0, f64::INFINITY);
            // Upward zero crossings of the velocity mark the displacement maxima, one per period.
            let mut crossings = Vec::new();
            let mut prev = nm.qd[0];
            for i in 1..=(steps_per_period as usize * 400) {
                nm.step(&[]).unwrap();
                let v = nm.qd[0];
                if prev > 0.0 && v <= 0.0 {
                    crossings.push((i as f64 - 1.0 + prev / (prev - v)) * dt);
                }
                prev = v;
            }
            let n = crossings.len() - 1;
            let period = (crossings[n] - crossings[0]) / n as f64;
            let exact = 2.0 * std::f64::consts::PI / omega;
            let err = period / exact - 1.0;
            let wdt = omega * dt;
            let theory = wdt / (2.0 * (wdt / 2.0).atan()) - 1.0;
            assert!(
                (err - theory).abs() < 2e-3 * theory,
                "{steps_per_period}: {err:e} vs {theory:e}"
            );
            assert!(
                (err / (wdt * wdt / 12.0) - 1.0).abs() < 0.01 + wdt * wdt / 10.0,
                "{err:e} vs {:e}",
                wdt * wdt / 12.0
            );
        }
    }

    #[test]
    fn undamped_constant_stiffness_conserves_energy_to_round_off() {
        let n = 72;
        let mut g = Lcg(5);
        let r = DMatrix::from_fn(n, n, |_, _| g.uniform() - 0.5);
        let k = &r * r.transpose() * 1e6 + DMatrix::identity(n, n) * 1e5;
        let mass = DMatrix::from_diagonal(&DVector::from_fn(n, |i, _| 0.5 + (i % 7) as f64));
        let v = DMatrix::from_fn(n, 12, |_, _| g.uniform() - 0.5);
        let s = LinearSystem::new(mass.clone(), DMatrix::zeros(n, n), k, v, DVector::zeros(n)).unwrap();
        let kmesh = vec![3e5; 12];
        let kfull = s.stiffness_at(&kmesh);
        let q0: Vec<f64> = (0..n).map(|_| g.uniform() - 0.5).collect();
        let energy = |nm: &Newmark| {
            let q = DVector::from_column_slice(&nm.q);
            let qd = DVector::from_column_slice(&nm.qd);
            0.5 * qd.dot(&(&mass * &qd)) + 0.5 * q.dot(&(&kfull * &q))
        };
        for kind in [SolverKind::Woodbury, SolverKind::Dense] {
            let mut nm = Newmark::new(
                &s,
                Scheme::new(1e-4, 0.0).unwrap(),
                kind,
                &[1e5; 12],
                &q0,
                &vec![0.0; n],
                &kmesh,
                &vec![0.0; n],
                f64::INFINITY,
            )
            .unwrap();
            let e0 = energy(&nm);
            let mut worst = 0.0_f64;
            for _ in 0..2000 {
                nm.step(&kmesh).unwrap();
                worst = worst.max((energy(&nm) / e0 - 1.0).abs());
            }
            assert!(worst < 1e-11, "{kind:?}: relative energy drift {worst:e}");
        }
    }

    #[test]
    fn hht_damps_the_highest_modes_and_reduces_to_newmark_at_zero() {
        // At ωΔt = 100 the trapezoidal rule keeps the amplitude; HHT α = −0.3 removes it within a few steps.
        let omega = 1e6;
        let dt = 1e-4;
        let run = |alpha: f64| {
            let mut nm = sdof_integrator(omega, dt, alpha, 1.0, 0.0, f64::INFINITY);
            for _ in 0..50 {
                nm.step(&[]).unwrap();
            }
            (nm.q[0].powi(2) + (nm.qd[0] / omega).powi(2)).sqrt()
        };
        assert!((run(0.0) - 1.0).abs() < 1e-12);
        assert!(run(-0.3) < 1e-3, "{}", run(-0.3));
        assert!(Scheme::new(dt, -0.5).unwrap_err().to_string().starts_with("hht_alpha:"));
        assert!(Scheme::new(dt, 0.1).unwrap_err().to_string().starts_with("hht_alpha:"));
    }

    #[test]
    fn divergence_and_non_finite_states_are_reported() {
        let mut nm = sdof_integrator(10.0, 1e-3, 0.0, 1.0, 0.0, 0.5);
        let mut failure = None;
        for _ in 0..1000 {
            if let Err(f) = nm.step(&[]) {
                failure = Some(f);
                break;
            }
        }
        assert!(matches!(failure, Some(StepFailure::Diverged { .. })), "{failure:?}");
        let mut nm = sdof_integrator(10.0, 1e-3, 0.0, f64::MAX, f64::MAX, f64::INFINITY);
        assert!(matches!(nm.step(&[]), Err(StepFailure::NonFinite { dof: 0 })));
    }
}
