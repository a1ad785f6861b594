//! Graham–Rodriguez equivalent mechanical model of the liquid (MODEL.md §2,
//! the paper's Appendix A with its printed errors corrected).
//!
//! The liquid of level `h` in a container of width `W` is a rigid mass `m_0`
//! with inertia `I_0` plus one spring–mass–damper per sloshing mode. Heights
//! `h_i` are measured upward from the undisturbed liquid centre; arms `l_*`
//! downward from the jib. Corrections against the printed paper:
//! `ω_i² = (jπg/W) tanh(jπh/W)` and `l_i = L + h_i`.

use super::params::{ParamError, Params};
use std::f64::consts::PI;

/// One sloshing mode `i` of the equivalent model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SloshMode {
    /// Sloshing mass `m_i` \[kg\].
    pub mass: f64,
    /// Height `h_i` of the mass above the liquid centre \[m\].
    pub height: f64,
    /// Spring stiffness `k_i` [N/m].
    pub stiffness: f64,
    /// Damper `c_i = 2 ζ ω_i m_i` [N s/m].
    pub damping: f64,
    /// Uncoupled natural frequency `ω_i` [rad/s].
    pub omega: f64,
    /// Arm `l_i = L + h_i` below the jib \[m\].
    pub arm: f64,
}

/// The equivalent mechanical model and the pendulum quantities built on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Equivalent {
    /// Liquid mass `m_f` \[kg\].
    pub m_f: f64,
    /// Rigid liquid mass `m_0` \[kg\].
    pub m_0: f64,
    /// Height `h_0` of the rigid mass above the liquid centre \[m\].
    pub h_0: f64,
    /// Liquid inertia `I_F` [kg m²].
    pub i_f: f64,
    /// Rigid-mass inertia `I_0` [kg m²].
    pub i_0: f64,
    /// Arm of the container's centre `l_c = a + H/2` \[m\].
    pub l_c: f64,
    /// Arm of the rigid liquid mass `l_0 = L + h_0` \[m\].
    pub l_0: f64,
    /// Total inertia about the jib `I_eq` [kg m²].
    pub i_eq: f64,
    /// First mass moment about the jib `M_l` [kg m].
    pub m_l: f64,
    /// Container mass and inertia (copied for the denominator of the solve).
    pub m_c: f64,
    pub i_c: f64,
    /// Damping ratio `ζ` and gravity `g`.
    pub zeta: f64,
    pub g: f64,
    /// Liquid level `h` \[m\] (scales the residual amplitude, eq. 15).
    pub level: f64,
    /// The sloshing modes, `i = 1..n`.
    pub modes: Vec<SloshMode>,
}

impl Equivalent {
    /// Builds the model for `p.n_modes` modes. `p` must have passed `validate`.
    pub fn new(p: &Params) -> Self {
        let (w, h, g) = (p.width, p.level, p.g);
        let m_f = p.liquid_mass();
        let r = h / w;
        let big_l = p.cable + p.height - h / 2.0;
        let mut modes = Vec::with_capacity(p.n_modes);
        let mut series = 0.0;
        for i in 1..=p.n_modes {
            let j = (2 * i - 1) as f64;
            let x = j * PI * r;
            let mass = 8.0 * m_f * x.tanh() / (PI.powi(3) * j.powi(3) * r);
            let height = h * (0.5 - (x / 2.0).tanh() / (x / 2.0));
            let stiffness = 8.0 * m_f * g * x.tanh().powi(2) / (PI * PI * j * j * h);
            let omega = (j * PI * g / w * x.tanh()).sqrt();
            modes.push(SloshMode {
                mass,
                height,
                stiffness,
                damping: 2.0 * p.zeta * omega * mass,
                omega,
                arm: big_l + height,
            });
            series += (j * PI * h / (2.0 * w)).tanh() / j.powi(5);
        }
        let sum_m: f64 = modes.iter().map(|m| m.mass).sum();
        let m_0 = m_f - sum_m;
        let h_0 = -modes.iter().map(|m| m.mass * m.height).sum::<f64>() / m_0;
        let i_f = m_f / 12.0 * (h * h - 3.0 * w * w + 768.0 * w.powi(3) / (PI.powi(5) * h) * series);
        let i_0 = i_f - m_0 * h_0 * h_0 - modes.iter().map(|m| m.mass * m.height * m.height).sum::<f64>();
        let l_c = p.cable + p.height / 2.0;
        let l_0 = big_l + h_0;
        let i_eq = p.i_c
            + p.m_c * l_c * l_c
            + i_0
            + m_0 * l_0 * l_0
            + modes.iter().map(|m| m.mass * m.arm * m.arm).sum::<f64>();
        let m_l = p.m_c * l_c + m_0 * l_0 + modes.iter().map(|m| m.mass * m.arm).sum::<f64>();
        Equivalent {
            m_f,
            m_0,
            h_0,
            i_f,
            i_0,
            l_c,
            l_0,
            i_eq,
            m_l,
            m_c: p.m_c,
            i_c: p.i_c,
            zeta: p.zeta,
            g,
            level: h,
            modes,
        }
    }

    /// Checks the derived quantities that the equations divide by or multiply with: finite,
    /// and positive where physics says so (masses, stiffnesses, frequencies, the inertia
    /// about the jib and the mass matrix's Schur complement `I_eq − Σ m_i l_i²`, whose
    /// positivity is the mass matrix's positive definiteness). Inputs that are each in range
    /// can still overflow or underflow these (`W = 5.6e-309`, `a = 1e300`, `g = 1.8e308`);
    /// `p` names the inputs in the message.
    pub fn check(&self, p: &Params) -> Result<(), ParamError> {
        let refuse = |name: &'static str, v: f64, rule: &str, formula: &str| {
            Err(ParamError::new(
                name,
                v,
                format!(
                    "{rule} ({formula}, from W = {:?}, H = {:?}, a = {:?}, h = {:?}, rho = {:?}, m_c = {:?}, \
                     I_c = {:?}, g = {:?}): the parameters are too extreme for the equivalent model",
                    p.width, p.height, p.cable, p.level, p.rho, p.m_c, p.i_c, p.g
                ),
            ))
        };
        let positive = |name: &'static str, v: f64, formula: &str| {
            if v.is_finite() && v > 0.0 { Ok(()) } else { refuse(name, v, "finite and > 0", formula) }
        };
        let finite = |name: &'static str, v: f64, formula: &str| {
            if v.is_finite() { Ok(()) } else { refuse(name, v, "finite", formula) }
        };
        positive("m_f (derived)", self.m_f, "m_f = rho W h")?;
        for (i, m) in self.modes.iter().enumerate() {
            let mode = |what: &str| format!("{what} of slosh mode {}", i + 1);
            positive("m_i (derived)", m.mass, &mode("sloshing mass m_i"))?;
            positive("omega_i (derived)", m.omega, &mode("omega_i² = (jπg/W) tanh(jπh/W)"))?;
            positive("omega_i² (derived)", m.omega * m.omega, &mode("omega_i²"))?;
            positive("k_i (derived)", m.stiffness, &mode("spring stiffness k_i"))?;
            finite("c_i (derived)", m.damping, &mode("damper c_i = 2 zeta omega_i m_i"))?;
            finite("h_i (derived)", m.height, &mode("height h_i"))?;
            finite("l_i (derived)", m.arm, &mode("arm l_i = L + h_i"))?;
            finite("m_i l_i² (derived)", m.mass * m.arm * m.arm, &mode("m_i l_i²"))?;
        }
        finite("m_0 (derived)", self.m_0, "rigid liquid mass m_0")?;
        finite("h_0 (derived)", self.h_0, "height h_0 of the rigid mass")?;
        finite("I_0 (derived)", self.i_0, "rigid-mass inertia I_0")?;
        finite("l_0 (derived)", self.l_0, "arm l_0 = L + h_0")?;
        positive("l_c (derived)", self.l_c, "arm l_c = a + H/2")?;
        positive("I_eq (derived)", self.i_eq, "inertia about the jib I_eq")?;
        positive("M_l (derived)", self.m_l, "first mass moment about the jib M_l")?;
        positive("g M_l (derived)", self.g * self.m_l, "swing stiffness g M_l")?;
        let reduced = self.i_eq - self.modes.iter().map(|m| m.mass * m.arm * m.arm).sum::<f64>();
        positive(
            "I_eq - sum m_i l_i² (derived)",
            reduced,
            "the mass matrix's Schur complement I_eq − Σ m_i l_i², > 0 for a positive definite mass matrix",
        )?;
        Ok(())
    }

    /// Number of sloshing modes `n`.
    pub fn n(&self) -> usize {
        self.modes.len()
    }

    /// State length `2n + 2`.
    pub fn state_len(&self) -> usize {
        2 * self.modes.len() + 2
    }
}
