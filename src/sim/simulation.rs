//! The plant driven by a command, integrated with a stop at every switch time (MODEL.md §5),
//! each piece of the drive by the method its length calls for ([`Solvers`]: DOP853 on a long
//! piece, Dormand–Prince 5(4) on a short one and under a held input).
//!
//! Two ways to reach a time: [`Simulation::advance_to`] lands the integrator on it exactly
//! (the held input of an external command may change there), and
//! [`Simulation::advance_dense`] lets the integrator take its natural steps, still stopping
//! at every switch time, and reads the state at the requested time from the dense output
//! of the step that covers it (a designed command does not change at a communication
//! point, so the step there is wasted work). The integrator may then stand ahead of the
//! reported time; a [`Snapshot`] carries that step so the future repeats bit for bit.
//!
//! The integrated vector is the plant state `[θ, q.., θ̇, q̇..]` followed by
//! one quadrature `∫ δ² dt` over the acceleration stage, from which Ψ comes
//! exactly. The jib's own position and velocity are not integrated: they are
//! known in closed form from the command.

use super::dopri::{SimError, Tolerances};
use super::exact::{ExactLinear, StepLengths};
use super::integrator::{Integrator, Method, Solvers};
use super::response::Response;
use crate::command::{Command, Shape};
use crate::model::{Modal, ModelKind, Plant};
use std::cell::Cell;

/// Most integrator steps (accepted and rejected) one call of [`Simulation::advance`],
/// [`Simulation::advance_to`] or [`Simulation::sample`] may take: one fmi2DoStep, or one
/// whole run of a script or a study.
///
/// The step length is bounded by the stiffest mode's stability limit (`h ω_max ≲ 3.3`), so
/// the cost of a call grows with its length, and nothing else stops a call over 10³⁰⁰ s.
/// A million steps are seconds of work (O(n) each, microseconds at a few modes), and cover
/// up to 3.3·10⁶/ω_max seconds of simulated time (over 30 000 s for the 40-mode model of
/// Table 1, ω_max ≈ 99 rad/s) once the motion has died down; fewer while the slosh modes
/// are excited and the error control sets the step. MODEL.md's maneuvers last seconds. A
/// longer run is split into several calls (communication steps, a shorter `t_end`).
pub const MAX_STEPS_PER_CALL: u64 = 1_000_000;

/// Most values (samples × (2n + 3)) one sampled response may hold: 2²⁴ `f64`, 128 MiB.
///
/// It is checked before anything is allocated: `t_end = 1e9` s at `dt_out = 1e-3` s would
/// otherwise ask for terabytes and abort the host. The limit is 3 million samples of the
/// one-mode model (an hour at 1 ms) or 260 000 of a 30-mode model, more than a plot or a
/// CSV can show.
pub const MAX_RESPONSE_VALUES: usize = 1 << 24;

/// What drives the jib.
#[derive(Clone, Debug, PartialEq)]
pub enum Drive {
    /// A designed command from t = 0.
    Command(Command),
    /// An acceleration held constant until changed (an FMU input); the jib
    /// position and velocity are integrated exactly from each change on.
    Hold { accel: f64, since: f64, x: f64, v: f64 },
}

impl Drive {
    /// Jib acceleration, velocity and position `(ü, u̇, u)` at `t`, exact.
    pub fn kinematics(&self, t: f64) -> (f64, f64, f64) {
        match self {
            Drive::Command(c) => c.motion(t),
            Drive::Hold { accel, since, x, v } => {
                let dt = t - since;
                (*accel, v + accel * dt, x + v * dt + 0.5 * accel * dt * dt)
            }
        }
    }

    /// [`Drive::kinematics`] at each of the ascending times `ts`.
    pub fn kinematics_at(&self, ts: &[f64]) -> Vec<(f64, f64, f64)> {
        match self {
            Drive::Command(c) => c.motions(ts),
            hold => ts.iter().map(|&t| hold.kinematics(t)).collect(),
        }
    }

    /// [`Drive::piece_at`] searched forward from the segment index `hint`, which it
    /// updates (see [`Command::piece_from`]).
    fn piece_from(&self, hint: &mut usize, t: f64) -> (f64, Piece<'_>) {
        match self {
            Drive::Command(c) => {
                let (end, shape) = c.piece_from(hint, t);
                match shape {
                    Some(shape) => (end, Piece::Shape(shape)),
                    None => (end, Piece::Const(0.0)),
                }
            }
            Drive::Hold { accel, .. } => (f64::INFINITY, Piece::Const(*accel)),
        }
    }

    /// The integrator for the command's segment `k` (an index [`Drive::piece_from`] left in
    /// its hint), by the segment's whole length ([`Method::for_piece`]): a piece entered in
    /// its middle (after a restore, a plant change) gets the method it had from its start.
    /// Dormand–Prince 5(4) for a held input, whose pieces are communication steps.
    fn method_of(&self, k: usize) -> Method {
        match self {
            Drive::Command(c) => {
                Method::for_piece(c.segments().get(k).map_or(f64::INFINITY, |s| s.end - s.start))
            }
            Drive::Hold { .. } => Method::Dopri5,
        }
    }

    /// [`Drive::method_of`] the segment in force at `t`.
    fn method_at(&self, t: f64) -> Method {
        let k = match self {
            Drive::Command(c) => c.segments().partition_point(|s| s.end <= t),
            Drive::Hold { .. } => 0,
        };
        self.method_of(k)
    }

    /// The piece in force on `[t, end)`: its end and its shape.
    fn piece_at(&self, t: f64) -> (f64, Piece<'_>) {
        match self {
            Drive::Command(c) => match c.piece_at(t) {
                (end, Some(shape)) => (end, Piece::Shape(shape)),
                (end, None) => (end, Piece::Const(0.0)),
            },
            Drive::Hold { accel, .. } => (f64::INFINITY, Piece::Const(*accel)),
        }
    }
}

/// A borrowed piece of the drive (no clone of a command's shape on the hot path).
#[derive(Clone, Copy)]
enum Piece<'a> {
    Shape(&'a Shape),
    Const(f64),
}

impl Piece<'_> {
    fn accel(&self, t: f64) -> f64 {
        match self {
            Piece::Shape(s) => s.accel(t),
            Piece::Const(a) => *a,
        }
    }
}

/// Why [`Simulation::advance`] returned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stop {
    /// The requested time was reached.
    Reached,
    /// A switch time of the command was reached before the requested time.
    Switch(f64),
}

/// A plant, its drive, and where the integration stands.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The plants, each with the time it takes over (the first from t = 0):
    /// the liquid level may change between legs.
    plants: Vec<(f64, Plant)>,
    /// Index of the plant in force.
    current: usize,
    drive: Drive,
    /// Plant state followed by the Ψ quadrature, where the integrator stands.
    y: Vec<f64>,
    /// Where the integrator stands (at or after the reported time `at`).
    t: f64,
    /// The reported time (equal to `t` unless the integrator is ahead of it), and while the
    /// integrator is ahead the state there, from the dense output of its last step: the
    /// reported state is `y` otherwise (see [`Simulation::reported`]).
    at: f64,
    y_at: Vec<f64>,
    /// The jib's `(ü, u̇, u)` at `at` (an FMU reads three outputs of it per step).
    jib_at: (f64, f64, f64),
    /// The integrators (see [`Solvers`]); the one in force integrates the current piece.
    solver: Solvers,
    /// The piece the stored FSAL derivative belongs to (its end time).
    piece_end: f64,
    /// The exact stepper's acceleration on the piece that ends at `piece_end` (its pieces
    /// are constant): a step that ends inside that piece takes it without a look-up.
    piece_accel: f64,
    /// Index of the command segment last in force: where the search for the next starts.
    piece_hint: usize,
    /// Index of the command segment at the reported time, where the next report's search starts.
    report_hint: usize,
    /// The exact stepper that replaces the integrator (see [`Simulation::step_linear_exactly`]).
    exact: Option<Box<ExactLinear>>,
    /// Model Exchange: the time of the last event, which chose the piece of the drive and the
    /// plant in force until the next one (see [`Simulation::event`]); NaN when this
    /// simulation integrates itself.
    event_at: f64,
    /// The last Ψ formed and its `(∫δ², window)`: read at every communication point, it
    /// changes only inside the Ψ window.
    psi_memo: Cell<(f64, f64, f64)>,
}

/// The step budget of one call: the step count at which it stops, and the interval it was
/// asked for (for the error).
struct Budget {
    until: u64,
    from: f64,
    to: f64,
}

/// The integration state that fully determines the future: restore it and
/// the same steps follow, bit for bit.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    /// The reported time and the state there.
    pub t: f64,
    pub y: Vec<f64>,
    /// The proposed next step of each integrator, `[Dormand–Prince 5(4), DOP853]`.
    pub h: [f64; 2],
    pub hold: Option<[f64; 4]>,
    /// The integrator's step when it stands ahead of `t` (see [`Simulation::advance_dense`]).
    pub ahead: Option<Ahead>,
    /// Model Exchange: `[last event time, jib velocity, jib position]` (the importer
    /// integrates the jib); None when the simulation integrates itself.
    pub importer: Option<[f64; 3]>,
    /// The step lengths the exact linear stepper has met, when the simulation steps with it.
    pub exact: Option<StepLengths>,
}

/// The last accepted step of an integrator standing ahead of the reported time: where it
/// stands and the dense-output coefficients of the step `[t_old, t_old + h_done]`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ahead {
    pub t: f64,
    pub y: Vec<f64>,
    pub t_old: f64,
    pub h_done: f64,
    /// The dense-output coefficient vectors (five of Dormand–Prince 5(4), eight of DOP853, as
    /// the piece's method), one after the other.
    pub cont: Vec<f64>,
}

impl Simulation {
    /// Starts `plant` at state `x0` (`2n + 2` values) at t = 0.
    pub fn new(plant: Plant, drive: Drive, x0: &[f64], tol: Tolerances) -> Result<Self, SimError> {
        tol.validate()?;
        let dim = plant.state_len();
        assert_eq!(x0.len(), dim, "the initial state has 2n + 2 values");
        let mut y = vec![0.0; dim + 1];
        y[..dim].copy_from_slice(x0);
        let jib_at = drive.kinematics(0.0);
        Ok(Simulation {
            solver: Solvers::new(dim + 1, dim, tol),
            plants: vec![(f64::NEG_INFINITY, plant)],
            current: 0,
            drive,
            y_at: y.clone(),
            y,
            t: 0.0,
            at: 0.0,
            jib_at,
            piece_end: f64::NAN,
            piece_accel: 0.0,
            piece_hint: 0,
            report_hint: 0,
            exact: None,
            event_at: f64::NAN,
            psi_memo: Cell::new((f64::NAN, f64::NAN, f64::NAN)),
        })
    }

    /// Replaces the plant by each of `changes` from its time on (ascending times,
    /// same number of modes): the liquid level changing between legs. The state
    /// carries over; each change time is a stop of the integrator.
    pub fn with_plant_changes(mut self, changes: Vec<(f64, Plant)>) -> Self {
        let dim = self.plant().state_len();
        assert!(
            changes.iter().all(|(_, p)| p.state_len() == dim),
            "a level change keeps the number of modes"
        );
        assert!(changes.windows(2).all(|w| w[0].0 <= w[1].0), "plant changes in time order");
        self.plants.truncate(1);
        self.plants.extend(changes);
        if self.plants.len() > 1 {
            self.exact = None;
        }
        self.sync_plant();
        self
    }

    /// From now on, steps the linear model exactly from switch to switch and to every
    /// requested time ([`ExactLinear`]: cached maps per step length) instead of integrating
    /// it, when the plant is linear, the only one of the run, and the drive a
    /// piecewise-constant command. Returns whether it does.
    pub fn step_linear_exactly(&mut self) -> bool {
        self.step_exactly_by(None)
    }

    /// [`Simulation::step_linear_exactly`] with the modal decomposition `modal` of `plant` at
    /// hand, which it takes when `plant` is the simulation's (else it decomposes its own):
    /// the caller that has decomposed the plant already saves a second decomposition, the
    /// most of a 30-mode unit's start.
    pub fn step_linear_exactly_with(&mut self, plant: &Plant, modal: &Modal) -> bool {
        self.step_exactly_by(Some((plant, modal)))
    }

    fn step_exactly_by(&mut self, known: Option<(&Plant, &Modal)>) -> bool {
        let constant = matches!(&self.drive, Drive::Command(c)
            if c.segments().iter().all(|s| matches!(s.shape, Shape::Const(_))));
        if self.plants.len() == 1 && self.plant().kind == ModelKind::Linear && constant {
            self.settle();
            self.exact = match known {
                Some((plant, modal)) if plant == self.plant() => ExactLinear::with_modal(plant, modal),
                _ => ExactLinear::new(self.plant()),
            }
            .map(Box::new);
            // the next step looks its piece up (and keeps its acceleration)
            self.piece_end = f64::NAN;
        }
        self.exact.is_some()
    }

    /// Whether the integrator stands ahead of the reported time.
    fn is_ahead(&self) -> bool {
        self.t != self.at
    }

    /// The state at the reported time, the Ψ quadrature last: `y_at` while the integrator
    /// stands ahead, else `y`. A step that ends on the reported time (every exact step, and
    /// an integrator's that lands) copies nothing: copied at each communication point, the
    /// state came back through wider loads than the step's stores, which the CPU cannot
    /// forward (about 9 % of the linear maneuver through the unit).
    fn reported(&self) -> &[f64] {
        if self.is_ahead() { &self.y_at } else { &self.y }
    }

    /// Brings the integrator back to the reported time: the dense-output state there
    /// becomes the integration state (before anything changes the drive or the tolerances,
    /// or a call that lands on its times exactly).
    fn settle(&mut self) {
        if self.is_ahead() {
            self.t = self.at;
            self.y.copy_from_slice(&self.y_at);
            self.solver.restart();
            self.piece_end = f64::NAN;
        }
    }

    /// Puts in force the plant that belongs to the current time.
    fn sync_plant(&mut self) {
        let due = self.plants.partition_point(|(t, _)| *t <= self.t).max(1) - 1;
        if due != self.current {
            self.current = due;
            self.solver.restart();
        }
    }

    /// Changes the integrator's tolerances from now on; the proposed step carries over.
    pub fn set_tolerances(&mut self, tol: Tolerances) -> Result<(), SimError> {
        tol.validate()?;
        self.settle();
        let (dim, controlled) = (self.y.len(), self.plant().state_len());
        self.solver.set_tolerances(tol, dim, controlled);
        self.piece_end = f64::NAN;
        Ok(())
    }

    /// The plant in force now.
    pub fn plant(&self) -> &Plant {
        &self.plants[self.current].1
    }

    /// The method that integrated the last piece (see [`Solvers`]).
    pub fn method(&self) -> Method {
        self.solver.method()
    }

    /// Current time \[s\].
    pub fn time(&self) -> f64 {
        self.at
    }

    /// Current plant state `[θ, q.., θ̇, q̇..]`.
    pub fn state(&self) -> &[f64] {
        &self.reported()[..self.plant().state_len()]
    }

    /// Number of accepted and rejected steps so far (the step budget counts from it).
    pub fn step_counts(&self) -> (u64, u64) {
        self.solver.counts()
    }

    /// End of the Ψ window: `t_a` for a command, never for a held input.
    pub fn accel_end(&self) -> f64 {
        match &self.drive {
            Drive::Command(c) => c.accel_end(),
            Drive::Hold { .. } => f64::INFINITY,
        }
    }

    /// Ψ \[mm\]: RMS of δ over `[0, min(t, t_a)]` (0 at t = 0).
    pub fn psi(&self) -> f64 {
        let (square_integral, window) =
            (self.reported()[self.plant().state_len()], self.at.min(self.accel_end()));
        // after t_a both stay as they are: the division and the square root are taken once
        let (q, w, psi) = self.psi_memo.get();
        if q.to_bits() == square_integral.to_bits() && w.to_bits() == window.to_bits() {
            return psi;
        }
        let psi = super::metrics::psi_mm(square_integral, window);
        self.psi_memo.set((square_integral, window, psi));
        psi
    }

    /// Jib acceleration, velocity and position `(ü, u̇, u)` now.
    pub fn jib(&self) -> (f64, f64, f64) {
        self.jib_at
    }

    /// Sets the reported time and the jib's motion there (at the integrator's time `t`, the
    /// reported state is the integrator's own: see [`Simulation::reported`]).
    fn report_at(&mut self, t: f64) {
        self.at = t;
        self.jib_at = match &self.drive {
            Drive::Command(c) => c.motion_from(&mut self.report_hint, t),
            hold => hold.kinematics(t),
        };
    }

    /// Changes a held input from now on (no effect on a command drive).
    pub fn set_hold(&mut self, accel: f64) {
        self.settle();
        let (_, v, x) = self.jib();
        if let Drive::Hold { accel: a, since, x: x0, v: v0 } = &mut self.drive {
            if *a != accel {
                *a = accel;
                *since = self.t;
                *x0 = x;
                *v0 = v;
                self.solver.restart();
            }
        }
        self.jib_at = self.drive.kinematics(self.at);
    }

    /// Integrates to `t_target` or to the next switch time, whichever comes first, in at
    /// most [`MAX_STEPS_PER_CALL`] steps.
    pub fn advance(&mut self, t_target: f64) -> Result<Stop, SimError> {
        self.settle();
        let budget = self.budget(t_target);
        let stop = self.run_piece(t_target, &budget, |_, _, _| {});
        self.report_at(self.t);
        stop
    }

    /// Integrates to `t_target`, through every switch on the way, in at most
    /// [`MAX_STEPS_PER_CALL`] steps.
    pub fn advance_to(&mut self, t_target: f64) -> Result<(), SimError> {
        self.settle();
        let budget = self.budget(t_target);
        let result = self.run_to(t_target, &budget);
        self.report_at(self.t);
        result
    }

    fn run_to(&mut self, t_target: f64, budget: &Budget) -> Result<(), SimError> {
        while let Stop::Switch(_) = self.run_piece(t_target, budget, |_, _, _| {})? {}
        Ok(())
    }

    /// 1 if the integrator's last step lies in the Ψ window (t_a is a switch time, so a step
    /// lies wholly inside or outside it), else 0.
    fn window_weight(&self) -> f64 {
        psi_weight(self.solver.last_step_start(), self.accel_end())
    }

    /// Reports the state at `t_target` from the integrator's natural steps: it steps on (still
    /// stopping at every switch time and plant change) until it stands at or after
    /// `t_target`, and the state there comes from the dense output of the step that covers
    /// it. At most [`MAX_STEPS_PER_CALL`] steps; allocates nothing.
    pub fn advance_dense(&mut self, t_target: f64) -> Result<(), SimError> {
        if t_target < self.at {
            return Err(SimError::Backwards { from: self.at, to: t_target });
        }
        if self.exact.is_some() {
            // exact steps cost the same for any length: land on t_target, in one step when it
            // lies in the piece of the last one
            if self.step_within_piece(t_target) {
                return Ok(());
            }
            return self.advance_to(t_target);
        }
        if self.t < t_target {
            if !self.is_ahead() {
                // the reported state leaves `y`: kept for a failed step to settle back to
                self.y_at.copy_from_slice(&self.y);
            }
            let budget = self.budget(t_target);
            while self.t < t_target {
                // the piece's end is the only stop: the integrator does not land on t_target
                if let Err(e) = self.integrate(f64::INFINITY, t_target, t_target, &budget, |_, _, _| {}) {
                    self.settle();
                    return Err(e);
                }
            }
        }
        self.report_at(t_target);
        if self.t != t_target {
            let weight = self.window_weight();
            let n = self.plant().n();
            dense_state(&mut self.solver, n, weight, t_target, &mut self.y_at);
        }
        Ok(())
    }

    /// One exact step from the reported time to `t_target` when it lies in the piece of the
    /// last exact step (at or before `piece_end`, a command's piece): what
    /// [`Simulation::advance_to`] does there, without its search for the piece, the plant and
    /// the budget (an exact step is one). Returns whether it stepped; it does nothing else.
    fn step_within_piece(&mut self, t_target: f64) -> bool {
        let accel_end = self.accel_end();
        let within =
            self.t < t_target && t_target <= self.piece_end && matches!(self.drive, Drive::Command(_));
        let Simulation { y, t, exact: Some(exact), piece_accel, .. } = self else {
            return false;
        };
        if !within {
            return false;
        }
        let weight = psi_weight(*t, accel_end);
        step_exactly(exact, y, t, *piece_accel, t_target, weight);
        self.report_at(self.t);
        true
    }

    /// The step budget of one call from now to `t_target`.
    fn budget(&self, t_target: f64) -> Budget {
        let (a, r) = self.step_counts();
        Budget { until: a.saturating_add(r).saturating_add(MAX_STEPS_PER_CALL), from: self.t, to: t_target }
    }

    /// Integrates over the piece in force up to `t_target`, calling
    /// `after_step(solver, t_new, y)` after every accepted step, until the step count
    /// reaches `budget.until`. Allocates nothing.
    fn run_piece(
        &mut self,
        t_target: f64,
        budget: &Budget,
        after_step: impl FnMut(&mut Integrator, f64, &[f64]),
    ) -> Result<Stop, SimError> {
        self.integrate(t_target, t_target, f64::INFINITY, budget, after_step)
    }

    /// Integrates over the piece in force, landing on `t_target` if it ends later, and
    /// returns once the integrator stands at or after `until` (≤ `t_target`) or at the
    /// piece's end.
    fn integrate(
        &mut self,
        t_target: f64,
        until: f64,
        dense_after: f64,
        budget: &Budget,
        mut after_step: impl FnMut(&mut Integrator, f64, &[f64]),
    ) -> Result<Stop, SimError> {
        if t_target < self.t {
            return Err(SimError::Backwards { from: self.t, to: t_target });
        }
        self.sync_plant();
        let accel_end = self.accel_end();
        let next_change = self.plants.get(self.current + 1).map_or(f64::INFINITY, |c| c.0);
        let Simulation {
            plants,
            current,
            drive,
            y,
            t,
            solver,
            piece_end,
            piece_accel,
            piece_hint,
            exact,
            ..
        } = self;
        let plant = &plants[*current].1;
        let (end, shape) = drive.piece_from(piece_hint, *t);
        let end = end.min(next_change);
        if end != *piece_end {
            solver.select(drive.method_of(*piece_hint));
            solver.restart();
            *piece_end = end;
        }
        let stop = end.min(t_target);
        // t_a is a switch time, so a piece lies wholly inside or outside the Ψ window.
        let weight = psi_weight(*t, accel_end);
        if let Some(exact) = exact.as_deref_mut() {
            if *t < stop {
                *piece_accel = shape.accel(*t);
                step_exactly(exact, y, t, *piece_accel, stop, weight);
            }
            return Ok(if stop < t_target { Stop::Switch(stop) } else { Stop::Reached });
        }
        let mut rhs = |t: f64, y: &[f64], dy: &mut [f64]| integrand(plant, weight, shape.accel(t), y, dy);
        let until = until.min(stop);
        while *t < until {
            if {
                let (a, r) = solver.counts();
                a.saturating_add(r)
            } >= budget.until
            {
                return Err(SimError::StepLimit {
                    limit: MAX_STEPS_PER_CALL,
                    from: budget.from,
                    to: budget.to,
                    reached: *t,
                });
            }
            *t = solver.step(&mut rhs, *t, y, stop, dense_after)?;
            after_step(solver, *t, y);
        }
        Ok(if stop < t_target { Stop::Switch(stop) } else { Stop::Reached })
    }

    /// Samples the response at `t_k = t_now + k·dt` up to `t_end`, using the
    /// integrator's dense output between its own steps (it stops only at
    /// switch times and at `t_end`).
    pub fn sample(&mut self, t_end: f64, dt: f64) -> Result<Response, SimError> {
        self.settle();
        let result = self.sample_here(t_end, dt);
        self.report_at(self.t);
        result
    }

    fn sample_here(&mut self, t_end: f64, dt: f64) -> Result<Response, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::OutputStep { value: dt });
        }
        let t0 = self.t;
        let width = self.y.len();
        // Counted in f64 and checked before any allocation (a cast would saturate silently).
        let samples = ((t_end - t0) / dt + 1e-9).floor().max(0.0) + 1.0;
        let max_samples = MAX_RESPONSE_VALUES / width;
        if !(t_end.is_finite() && samples <= max_samples as f64) {
            return Err(SimError::Samples {
                from: t0,
                t_end,
                dt,
                samples,
                width,
                limit: MAX_RESPONSE_VALUES,
                max_samples,
            });
        }
        let count = samples as usize;
        let alloc = |e: std::collections::TryReserveError| SimError::Allocation {
            samples: count,
            width,
            reason: e.to_string(),
        };
        let mut times: Vec<f64> = Vec::new();
        times.try_reserve_exact(count).map_err(alloc)?;
        let mut flat: Vec<f64> = Vec::new();
        flat.try_reserve_exact(count * width).map_err(alloc)?;
        let budget = self.budget(t_end);
        let n = self.plant().n();
        times.push(t0);
        flat.extend_from_slice(&self.y);
        if self.exact.is_some() {
            for k in 1..count {
                let ts = t0 + k as f64 * dt;
                self.run_to(ts, &budget)?;
                times.push(ts);
                flat.extend_from_slice(&self.y);
            }
            self.run_to(t_end, &budget)?;
            return Ok(Response::new(&self.plants, &self.drive, self.accel_end(), times, flat));
        }
        let mut k = 1;
        let accel_end = self.accel_end();
        loop {
            let weight = psi_weight(self.t, accel_end);
            let stop = self.integrate(t_end, t_end, f64::NEG_INFINITY, &budget, |solver, t_new, y| {
                while k < count {
                    let ts = t0 + k as f64 * dt;
                    if ts > t_new {
                        break;
                    }
                    let at = flat.len();
                    flat.extend_from_slice(y);
                    if ts != t_new {
                        dense_state(solver, n, weight, ts, &mut flat[at..]);
                    }
                    times.push(ts);
                    k += 1;
                }
            })?;
            if stop == Stop::Reached {
                break;
            }
        }
        let resp = Response::new(&self.plants, &self.drive, self.accel_end(), times, flat);
        Ok(resp)
    }

    /// The state that determines the future (see [`Snapshot`]).
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            t: self.at,
            y: self.reported().to_vec(),
            h: self.solver.proposals(),
            ahead: self.is_ahead().then(|| {
                let (t_old, h_done, cont) = self.solver.last_step();
                Ahead { t: self.t, y: self.y.clone(), t_old, h_done, cont }
            }),
            hold: match self.drive {
                Drive::Hold { accel, since, x, v } => Some([accel, since, x, v]),
                Drive::Command(_) => None,
            },
            importer: self.event_at.is_finite().then_some([self.event_at, self.jib_at.1, self.jib_at.2]),
            exact: self.exact.as_ref().map(|e| e.lengths()),
        }
    }

    /// Restores a [`Snapshot`] taken from a simulation of the same plant and drive.
    ///
    /// A snapshot may come from outside (a serialized FMU state), so it is checked as
    /// strictly as a simulation could have produced it before anything changes: the plant's
    /// number of values, all finite, a non-negative Ψ quadrature, a finite time ≥ 0, a
    /// proposed step finite and ≥ 0 (0: the integrator chooses), a held input that is
    /// finite and was set no later than now, and the exact linear stepper's step lengths
    /// exactly when the simulation steps with it ([`StepLengths::check`]; its maps are built
    /// again for them). On an error the simulation is unchanged.
    pub fn restore(&mut self, s: &Snapshot) -> Result<(), String> {
        if s.y.len() != self.y.len() {
            return Err(format!("the state has {} values, this plant needs {}", s.y.len(), self.y.len()));
        }
        if let Some((i, v)) = s.y.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(format!("value {i} of the state is {v}: every value must be finite"));
        }
        let quadrature = s.y[self.y.len() - 1];
        if quadrature < 0.0 {
            return Err(format!("the Ψ quadrature ∫δ²dt is {quadrature}: it cannot be negative"));
        }
        if !(s.t.is_finite() && s.t >= 0.0) {
            return Err(format!("the time {} s is not allowed: it must be finite and >= 0", s.t));
        }
        if !s.h.iter().all(|h| h.is_finite() && *h >= 0.0) {
            return Err(format!(
                "the proposed steps {:?} s are not allowed: each must be finite and >= 0",
                s.h
            ));
        }
        if let Some(hold) = s.hold {
            if hold.iter().any(|v| !v.is_finite()) || !(0.0..=s.t).contains(&hold[1]) {
                return Err(format!(
                    "the held input [accel, since, x, v] = {hold:?} is not allowed: all finite, \
                     set between 0 and the time {} s",
                    s.t
                ));
            }
        }
        if let Some(a) = &s.ahead {
            let coefficients = self.drive.method_at(a.t_old).dense_coefficients() * self.y.len();
            if a.y.len() != self.y.len() || a.cont.len() != coefficients {
                return Err(format!(
                    "the integrator's step has {} values and {} dense-output coefficients, this \
                     plant needs {} and {}",
                    a.y.len(),
                    a.cont.len(),
                    self.y.len(),
                    coefficients
                ));
            }
            if a.y.iter().chain(&a.cont).any(|v| !v.is_finite()) || a.y[self.y.len() - 1] < 0.0 {
                return Err("the integrator's step has a non-finite value or a negative Ψ quadrature: \
                            every value must be finite, the quadrature >= 0"
                    .into());
            }
            let ordered = a.t_old.is_finite() && a.t.is_finite() && a.t_old <= s.t && s.t < a.t;
            let length = a.h_done.is_finite()
                && a.h_done > 0.0
                && (a.t_old + a.h_done - a.t).abs() <= 1e-9 * a.t.abs().max(1.0);
            if !(ordered && length) {
                return Err(format!(
                    "the integrator's step [{}, {}] of length {} is not allowed: it must cover the \
                     time {} s and end after it, its length > 0 the difference of its ends",
                    a.t_old, a.t, a.h_done, s.t
                ));
            }
        }
        if let Some(me) = s.importer {
            if me.iter().any(|v| !v.is_finite()) || !(0.0..=s.t).contains(&me[0]) || s.ahead.is_some() {
                return Err(format!(
                    "the Model Exchange state [event time, v, x] = {me:?} is not allowed: all \
                     finite, the event between 0 and the time {} s, no integrator step ahead",
                    s.t
                ));
            }
        }
        match (&self.drive, s.hold) {
            (Drive::Hold { .. }, Some(_)) if s.ahead.is_some() => {
                return Err("the state of an external input has the integrator ahead of the input's \
                            time: only a designed command drive steps ahead"
                    .into());
            }
            (Drive::Hold { .. }, Some(_)) | (Drive::Command(_), None) => {}
            _ => {
                return Err(
                    "the state was saved with another kind of drive (command or external input)".into()
                );
            }
        }
        match (&self.exact, &s.exact) {
            (Some(_), Some(met)) if s.ahead.is_none() => met.check()?,
            (Some(_), Some(_)) => {
                return Err("the state has the integrator ahead of the exact linear stepper's time: \
                            the exact stepper lands on every time"
                    .into());
            }
            (None, None) => {}
            (Some(_), None) | (None, Some(_)) => {
                return Err("the state was saved by a run that steps the linear model otherwise (exactly \
                            or by the integrator)"
                    .into());
            }
        }
        self.y_at.copy_from_slice(&s.y);
        match &s.ahead {
            Some(a) => {
                self.t = a.t;
                self.y.copy_from_slice(&a.y);
                self.solver.select(self.drive.method_at(a.t_old));
                self.solver.set_last_step(a.t_old, a.h_done, &a.cont);
            }
            None => {
                self.t = s.t;
                self.y.copy_from_slice(&s.y);
            }
        }
        self.solver.set_proposals(s.h);
        self.solver.restart();
        self.piece_end = f64::NAN;
        self.sync_plant();
        if let (Drive::Hold { accel, since, x, v }, Some([a, s0, x0, v0])) = (&mut self.drive, s.hold) {
            (*accel, *since, *x, *v) = (a, s0, x0, v0);
        }
        if let (Some(exact), Some(met)) = (self.exact.as_deref_mut(), &s.exact) {
            exact.remember(met);
        }
        self.report_at(s.t);
        self.event_at = f64::NAN;
        if let Some([event_at, v, x]) = s.importer {
            self.event(event_at, 0.0);
            self.place(s.t, &s.y, v, x);
        }
        Ok(())
    }

    // ---- Model Exchange: the importer's integrator owns the state ----

    /// An event at `t` (the start, a switch time of the command, a level change): the piece
    /// of the drive and the plant in force on `[t, next)` are the ones [`Simulation::derivatives`]
    /// uses from now on, at whatever time is placed, until the next event. The right-hand
    /// side is smooth between events, so an importer's integrator that stops at each (FMI's
    /// time events) never steps across a step of the command. A switch within `slack` after
    /// `t` counts as passed: an importer handles an event at a time that matches the one
    /// announced to its own tolerance (FMPy: 1e-9 relative), and the piece that ends there
    /// must not be announced again. Returns the next event's time, None when nothing
    /// changes any more.
    pub fn event(&mut self, t: f64, slack: f64) -> Option<f64> {
        self.event_at = t;
        let mut from = t;
        let next = loop {
            self.current = self.plants.partition_point(|(c, _)| *c <= from).max(1) - 1;
            let (end, _) = self.drive.piece_at(from);
            let next_change = self.plants.get(self.current + 1).map_or(f64::INFINITY, |c| c.0);
            let next = end.min(next_change);
            if next - t > slack || !next.is_finite() {
                break next;
            }
            from = next;
        };
        self.event_at = from;
        self.solver.restart();
        self.piece_end = f64::NAN;
        next.is_finite().then_some(next)
    }

    /// Places the simulation at time `t` with the integrated vector `y` (the plant state and
    /// the Ψ quadrature, `2n + 3` values) and the jib's velocity `v` and position `x`, as an
    /// importer's integrator has them; every output then reads from there.
    pub fn place(&mut self, t: f64, y: &[f64], v: f64, x: f64) {
        self.t = t;
        self.at = t;
        self.y.copy_from_slice(y);
        self.y_at.copy_from_slice(y);
        let at = if self.event_at.is_finite() { self.event_at } else { t };
        let (_, piece) = self.drive.piece_at(at);
        self.jib_at = (piece.accel(t), v, x);
    }

    /// The integrated vector `[θ, q.., θ̇, q̇.., ∫δ²]` now.
    pub fn integrated(&self) -> &[f64] {
        self.reported()
    }

    /// The time derivative of the integrated vector where the simulation is placed, under the
    /// jib acceleration `accel`, with the plant and the Ψ window of the last event: the same
    /// right-hand side the integrator uses.
    pub fn derivatives(&self, accel: f64, dy: &mut [f64]) {
        let at = if self.event_at.is_finite() { self.event_at } else { self.at };
        let weight = psi_weight(at, self.accel_end());
        integrand(self.plant(), weight, accel, self.reported(), dy);
    }
}

/// The weight of `δ²` in Ψ's quadrature over a step or piece that starts at `t`: 1 inside the
/// Ψ window `[0, t_a)` (`accel_end` = t_a), else 0. t_a is a switch time, so a step lies wholly
/// inside or outside the window and its start decides.
fn psi_weight(t: f64, accel_end: f64) -> f64 {
    if t < accel_end { 1.0 } else { 0.0 }
}

/// One exact step of the plant and Ψ's quadrature in `y` from `*t` to `stop` under the
/// constant acceleration `accel`, with the step's Ψ weight; `*t` becomes `stop`.
fn step_exactly(exact: &mut ExactLinear, y: &mut [f64], t: &mut f64, accel: f64, stop: f64, weight: f64) {
    let (x, quadrature) = y.split_at_mut(y.len() - 1);
    // the rounding of the time: 4 ulps of the step's end
    let slack = 4.0 * f64::EPSILON * stop.abs().max(1.0);
    exact.step(x, &mut quadrature[0], accel, stop - *t, weight, slack);
    *t = stop;
}

/// The integrand: the plant's equations of motion under the jib acceleration `accel`, and the
/// Ψ quadrature's `weight · δ²` (weight 1 in the Ψ window, else 0).
fn integrand(plant: &Plant, weight: f64, accel: f64, y: &[f64], dy: &mut [f64]) {
    let dim = plant.state_len();
    let delta = plant.rhs(&y[..dim], accel, &mut dy[..dim]);
    dy[dim] = weight * delta * delta;
}

/// The state `[θ, q.., θ̇, q̇.., ∫δ²]` at `t` inside the integrator's last step, into `out`:
/// the plant from the dense output, the Ψ quadrature (`weight`: 1 in the Ψ window) from the
/// dense wave height (see [`super::Dopri5::dense_square_integral`] and
/// [`super::Dop853::dense_square_integral`]).
fn dense_state(solver: &mut Integrator, n: usize, weight: f64, t: f64, out: &mut [f64]) {
    let quadrature = 2 * n + 2;
    // the plant's components: the quadrature's own dense output is not the one reported
    solver.dense(t, &mut out[..quadrature]);
    if weight != 0.0 {
        out[quadrature] = solver.step_start(quadrature) + solver.dense_square_integral(t, 1..n + 1);
    } else {
        // outside the Ψ window the quadrature is constant over the step
        out[quadrature] = solver.step_start(quadrature);
    }
}
