//! A sampled response. It keeps the integrated rows `[θ, q.., θ̇, q̇.., ∫δ²]`
//! and the jib's kinematics; the derived signals (δ, F_x, Ψ) are computed
//! when asked for, so that sampling stays cheap.

use super::metrics::{psi_mm, residual_amplitude};
use super::simulation::Drive;
use crate::model::{Modal, Plant};
use std::sync::OnceLock;

/// Samples of one run at times `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct Response {
    n: usize,
    /// Time \[s\].
    pub t: Vec<f64>,
    /// Jib position \[m\], velocity [m/s] and acceleration [m/s²].
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    pub u_acc: Vec<f64>,
    /// Rows `[θ, q_1..q_n, θ̇, q̇_1..q̇_n, ∫δ²dt]`, one per sample.
    rows: Vec<f64>,
    accel_end: f64,
    /// Per plant in force (from its start time): the wall-force coefficients of eq. (11).
    walls: Vec<Wall>,
}

/// One plant, in force from `from`: its `m_f g`, `k_i`, `c_i` (eq. 11) and level, and its
/// frequencies of eq. (15) when they are first asked for (an eigen-decomposition: most
/// responses are read for other signals).
#[derive(Clone, Debug)]
struct Wall {
    from: f64,
    plant: Plant,
    /// The coupled natural frequencies that weigh eq. (15) (NaN if the eigen-decomposition
    /// failed).
    omega_n: OnceLock<Vec<f64>>,
}

impl Wall {
    fn omega_n(&self) -> &[f64] {
        self.omega_n.get_or_init(|| {
            Modal::new(&self.plant).map_or_else(|_| vec![f64::NAN], |m| m.natural_frequencies())
        })
    }
}

/// The frequencies are derived from the plant: whether they were asked for yet does not count.
impl PartialEq for Wall {
    fn eq(&self, o: &Self) -> bool {
        (self.from, &self.plant) == (o.from, &o.plant)
    }
}

impl Response {
    pub(crate) fn new(
        plants: &[(f64, Plant)],
        drive: &Drive,
        accel_end: f64,
        t: Vec<f64>,
        rows: Vec<f64>,
    ) -> Self {
        let motion = drive.kinematics_at(&t);
        let u_acc = motion.iter().map(|m| m.0).collect();
        let v = motion.iter().map(|m| m.1).collect();
        let x = motion.iter().map(|m| m.2).collect();
        let walls = plants
            .iter()
            .map(|(from, p)| Wall { from: *from, plant: p.clone(), omega_n: OnceLock::new() })
            .collect();
        Response { n: plants[0].1.n(), t, x, v, u_acc, rows, accel_end, walls }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Number of sloshing modes of the plant.
    pub fn modes(&self) -> usize {
        self.n
    }

    /// Plant state `[θ, q.., θ̇, q̇..]` at sample `k`.
    pub fn state(&self, k: usize) -> &[f64] {
        let w = 2 * self.n + 3;
        &self.rows[k * w..k * w + w - 1]
    }

    fn map(&self, f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
        self.rows.chunks_exact(2 * self.n + 3).map(f).collect()
    }

    /// Swing angle θ \[rad\].
    pub fn theta(&self) -> Vec<f64> {
        self.map(|r| r[0])
    }

    /// Swing rate θ̇ [rad/s].
    pub fn theta_dot(&self) -> Vec<f64> {
        self.map(|r| r[self.n + 1])
    }

    /// Slosh displacement `q_i` of mode `i` (1-based) \[m\].
    pub fn q(&self, i: usize) -> Vec<f64> {
        self.map(|r| r[i])
    }

    /// Slosh rate `q̇_i` of mode `i` (1-based) [m/s].
    pub fn q_dot(&self, i: usize) -> Vec<f64> {
        self.map(|r| r[self.n + 1 + i])
    }

    /// Wall wave height `δ = Σ q_i` \[m\].
    pub fn delta(&self) -> Vec<f64> {
        self.map(|r| r[1..=self.n].iter().sum())
    }

    /// Wall force `F_x` (eq. 11) [N/m: per metre of container depth], with the coefficients of the plant in force at each sample.
    pub fn wall_force(&self) -> Vec<f64> {
        let w = 2 * self.n + 3;
        self.t
            .iter()
            .zip(self.rows.chunks_exact(w))
            .map(|(&t, r)| self.wall_at(t).plant.wall_force(&r[..w - 1]))
            .collect()
    }

    /// The plant's data in force at `t`.
    fn wall_at(&self, t: f64) -> &Wall {
        &self.walls[self.walls.partition_point(|w| w.from <= t).max(1) - 1]
    }

    /// Residual vibration amplitude (eq. 15) of the state at each sample [-], with the
    /// frequencies and the level of the plant in force there (the FMU's `vib_amp`).
    pub fn vib_amp(&self) -> Vec<f64> {
        let w = 2 * self.n + 3;
        self.t
            .iter()
            .zip(self.rows.chunks_exact(w))
            .map(|(&t, r)| {
                let wall = self.wall_at(t);
                residual_amplitude(&r[..w - 1], wall.omega_n(), wall.plant.model.level)
            })
            .collect()
    }

    /// Ψ so far \[mm\]: RMS of δ over `[0, min(t, t_a)]`.
    pub fn psi(&self) -> Vec<f64> {
        self.t
            .iter()
            .zip(self.rows.chunks_exact(2 * self.n + 3))
            .map(|(&t, r)| psi_mm(r[2 * self.n + 2], t.min(self.accel_end)))
            .collect()
    }

    /// Largest `|δ|` \[m\].
    pub fn max_delta(&self) -> f64 {
        self.delta().iter().fold(0.0, |m, d| m.max(d.abs()))
    }

    /// Largest `|θ|` \[rad\].
    pub fn max_theta(&self) -> f64 {
        self.theta().iter().fold(0.0, |m, d| m.max(d.abs()))
    }

    /// The names [`Response::column`] knows: the FMU's output names, in the FMU's order,
    /// `time` first as FMPy writes it (units: s, m, m/s, m/s², rad, rad/s, m, N/m, 1, mm,
    /// then m and m/s). Every column is in SI units but Ψ, which is in mm as the FMU's `psi`
    /// is: its column is `psi_mm`, named with its unit.
    pub fn column_names(&self) -> Vec<String> {
        let mut names: Vec<String> =
            ["time", "x", "v", "u_acc", "theta", "theta_dot", "delta", "F_wall", "vib_amp", "psi_mm"]
                .map(String::from)
                .to_vec();
        names.extend((1..=self.n).map(|i| format!("q[{i}]")));
        names.extend((1..=self.n).map(|i| format!("q_dot[{i}]")));
        names
    }

    /// A column by name (see [`Response::column_names`]).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let mode = |prefix: &str| {
            let index = name.strip_prefix(prefix)?.strip_prefix('[')?.strip_suffix(']')?;
            index.parse::<usize>().ok().filter(|i| (1..=self.n).contains(i))
        };
        Some(match name {
            "time" => self.t.clone(),
            "x" => self.x.clone(),
            "v" => self.v.clone(),
            "u_acc" => self.u_acc.clone(),
            "theta" => self.theta(),
            "theta_dot" => self.theta_dot(),
            "delta" => self.delta(),
            "F_wall" => self.wall_force(),
            "vib_amp" => self.vib_amp(),
            "psi_mm" => self.psi(),
            _ => {
                if let Some(i) = mode("q_dot") {
                    self.q_dot(i)
                } else {
                    self.q(mode("q")?)
                }
            }
        })
    }
}
