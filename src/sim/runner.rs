//! The one place a run is assembled: parameters checked, the plant and its coupled
//! frequencies built, every leg of a maneuver designed, and the [`Simulation`] set up from
//! the initial state. A single move is the one-leg maneuver `move_to(d)` ([`Rig::single_move`]).
//!
//! Callers then step or sample the simulation as they need: the FMU steps it to each
//! communication point (`fmi/run.rs`), scripts and the command line sample it
//! ([`Rig::sampled`]), the studies run a designed command to its end (`study::Testbed`).

use super::dopri::{SimError, Tolerances};
use super::legs::{leg_residuals, torb_legs};
use super::response::Response;
use super::simulation::{Drive, Simulation};
use crate::command::{Command, DesignError, DesignSpec, Leg, Schedule, plan_legs};
use crate::model::{Equivalent, Modal, ModalError, ModelKind, ParamError, Params, Plant};
use thiserror::Error;

/// A failure to assemble or run a maneuver.
#[derive(Debug, Error)]
pub enum RunError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Design(#[from] DesignError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Modal(#[from] ModalError),
    /// An initial state of the wrong length.
    #[error(
        "the initial state has {len} values: it must have 2 n + 2 = {expected} (θ, q_1..q_n, θ̇, q̇_1..q̇_n)"
    )]
    StateLength { len: usize, expected: usize },
}

/// A checked plant ready to be driven: its parameters, its equations and the integrator's
/// tolerances.
#[derive(Clone, Debug)]
pub struct Rig {
    pub params: Params,
    pub model: ModelKind,
    pub tolerances: Tolerances,
    pub plant: Plant,
}

/// A designed maneuver and the simulation that will run it (at t = 0, not yet stepped).
#[derive(Clone, Debug)]
pub struct Maneuver {
    /// Every leg as designed, and all of them laid end to end as one command.
    pub schedule: Schedule,
    pub sim: Simulation,
}

/// How a run is sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// End of the run \[s\] (None: the end of the maneuver + 2 s).
    pub t_end: Option<f64>,
    /// Output step \[s\].
    pub dt_out: f64,
}

/// One leg of a sampled run.
#[derive(Clone, Debug, PartialEq)]
pub struct LegOutcome {
    /// `move_to`, `dwell` or `set_level`.
    pub kind: &'static str,
    /// When it starts and ends \[s\].
    pub start: f64,
    pub end: f64,
    /// Jib position at its start and end \[m\].
    pub from: f64,
    pub to: f64,
    /// Liquid level during the leg \[m\].
    pub level: f64,
    /// The move's step length \[s\] and number of steps (0 for other legs).
    pub dtau: f64,
    pub steps: usize,
    /// Residual amplitude (eq. 15) at the leg's end, and that of the same leg by TORB
    /// (moves of a run from rest only).
    pub residual: Option<(f64, f64)>,
}

/// A sampled maneuver: the response and what each leg became.
#[derive(Clone, Debug)]
pub struct Sampled {
    pub response: Response,
    /// Duration of the maneuver \[s\] and end of its first acceleration stage \[s\].
    pub duration: f64,
    pub t_a: f64,
    pub legs: Vec<LegOutcome>,
}

impl Rig {
    /// The plant `p` (checked) with `model` equations, integrated with `tolerances` (checked).
    pub fn new(p: &Params, model: ModelKind, tolerances: Tolerances) -> Result<Rig, RunError> {
        p.validate()?;
        tolerances.validate()?;
        let plant = Plant::new(Equivalent::new(p), model);
        Ok(Rig { params: p.clone(), model, tolerances, plant })
    }

    /// Coupled natural frequencies `ω_{n,1..n+1}` of the plant \[rad/s\], the weights of the
    /// residual amplitude (eq. 15). They come from the linearization, whatever the `model`.
    pub fn natural_frequencies(&self) -> Result<Vec<f64>, RunError> {
        Ok(self.modal()?.natural_frequencies())
    }

    /// The modal decomposition of the plant's linearization.
    pub fn modal(&self) -> Result<Modal, RunError> {
        Ok(Modal::new(&self.plant)?)
    }

    /// The state at rest (all `2n + 2` values 0).
    pub fn rest(&self) -> Vec<f64> {
        vec![0.0; self.plant.state_len()]
    }

    /// `x0`, or rest when it is empty; an error when its length is not the plant's.
    fn initial<'a>(&self, x0: &'a [f64], rest: &'a mut Vec<f64>) -> Result<&'a [f64], RunError> {
        let expected = self.plant.state_len();
        if x0.is_empty() {
            *rest = self.rest();
            return Ok(rest);
        }
        if x0.len() != expected {
            return Err(RunError::StateLength { len: x0.len(), expected });
        }
        Ok(x0)
    }

    /// Designs every leg of `legs` (the jib starting at `start`, the plant at `x0`; empty:
    /// rest) and sets up their simulation, the plant of each later level taking over when its
    /// level is set.
    pub fn maneuver(&self, legs: &[Leg], start: f64, x0: &[f64]) -> Result<Maneuver, RunError> {
        let mut rest = Vec::new();
        let x0 = self.initial(x0, &mut rest)?;
        let schedule = plan_legs(&self.params, legs, start, x0)?;
        let sim = self.schedule_simulation(&schedule, x0)?;
        Ok(Maneuver { schedule, sim })
    }

    /// The one-leg maneuver `move_to(d)` with the command `spec` designs, from `x0`. Its
    /// design errors are the command's own (no leg to name: the move is the whole run).
    pub fn single_move(&self, spec: &DesignSpec, x0: &[f64]) -> Result<Maneuver, RunError> {
        let legs = [Leg::MoveTo { to: self.params.distance, spec: spec.clone() }];
        self.maneuver(&legs, 0.0, x0).map_err(|e| match e {
            RunError::Design(DesignError::Leg { source, .. }) => RunError::Design(*source),
            other => other,
        })
    }

    /// The simulation of a planned `schedule` from `x0` (its length checked by the caller).
    fn schedule_simulation(&self, schedule: &Schedule, x0: &[f64]) -> Result<Simulation, RunError> {
        let sim = Simulation::new(
            self.plant.clone(),
            Drive::Command(schedule.command.clone()),
            x0,
            self.tolerances,
        )?
        .with_plant_changes(schedule.plant_changes(&self.params, self.model));
        Ok(sim)
    }

    /// A simulation of a command designed elsewhere (for another plant, say), from `x0`
    /// (empty: rest).
    pub fn command(&self, command: &Command, x0: &[f64]) -> Result<Simulation, RunError> {
        let mut rest = Vec::new();
        let x0 = self.initial(x0, &mut rest)?;
        Ok(Simulation::new(self.plant.clone(), Drive::Command(command.clone()), x0, self.tolerances)?)
    }

    /// A simulation of the jib following a held input, `accel` \[m/s²\] until changed, from `x0`
    /// (empty: rest).
    pub fn hold(&self, accel: f64, x0: &[f64]) -> Result<Simulation, RunError> {
        let mut rest = Vec::new();
        let x0 = self.initial(x0, &mut rest)?;
        let drive = Drive::Hold { accel, since: 0.0, x: 0.0, v: 0.0 };
        Ok(Simulation::new(self.plant.clone(), drive, x0, self.tolerances)?)
    }

    /// From each level change of `schedule`, the coupled frequencies of the plant in force.
    pub fn later_frequencies(&self, schedule: &Schedule) -> Result<Vec<(f64, Vec<f64>)>, RunError> {
        schedule
            .plant_changes(&self.params, self.model)
            .iter()
            .map(|(t, p)| Ok((*t, Modal::new(p)?.natural_frequencies())))
            .collect()
    }

    /// Residual amplitude (eq. 15) at the end of each move leg of `schedule` run from `x0`
    /// (None for other legs), with the frequencies and level of the plant in force there.
    pub fn leg_residuals(&self, schedule: &Schedule, x0: &[f64]) -> Result<Vec<Option<f64>>, RunError> {
        let mut rest = Vec::new();
        let x0 = self.initial(x0, &mut rest)?;
        leg_residuals(self.schedule_simulation(schedule, x0)?, schedule)
    }

    /// Designs and samples `legs` from `start` and `x0` (empty: rest). Each move's residual is
    /// read next to that of the same legs made by TORB from the same start and initial state
    /// (TORB ignores the initial state in its design, as the disturbance study's reference).
    pub fn sampled(
        &self,
        legs: &[Leg],
        start: f64,
        x0: &[f64],
        sampling: Sampling,
    ) -> Result<Sampled, RunError> {
        let mut rest = Vec::new();
        let x0 = self.initial(x0, &mut rest)?;
        let Maneuver { schedule, mut sim } = self.maneuver(legs, start, x0)?;
        let duration = schedule.duration();
        let response = sim.sample(sampling.t_end.unwrap_or(duration + 2.0), sampling.dt_out)?;
        let shaped = self.leg_residuals(&schedule, x0)?;
        let torb = plan_legs(&self.params, &torb_legs(legs), start, x0)?;
        let torb = self.leg_residuals(&torb, x0)?;
        let residuals: Vec<_> = shaped.into_iter().zip(torb).map(|(s, t)| s.zip(t)).collect();
        let legs = schedule
            .legs
            .iter()
            .zip(residuals)
            .map(|(l, residual)| LegOutcome {
                kind: match l.leg {
                    Leg::MoveTo { .. } => "move_to",
                    Leg::Dwell { .. } => "dwell",
                    Leg::SetLevel { .. } => "set_level",
                },
                start: l.start,
                end: l.end,
                from: l.from,
                to: l.to,
                level: l.level,
                dtau: l.plan.as_ref().map_or(0.0, |p| p.dtau),
                steps: l.plan.as_ref().map_or(0, |p| p.amplitudes.len()),
                residual,
            })
            .collect();
        Ok(Sampled { response, duration, t_a: schedule.command.accel_end(), legs })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::{CommandKind, plan_detailed};

    #[test]
    fn a_single_move_is_the_move_s_own_design() {
        let p = Params::default();
        let rig = Rig::new(&p, ModelKind::Nonlinear, Tolerances::default()).unwrap();
        let x0 = rig.rest();
        for command in [
            CommandKind::Msic,
            CommandKind::Torb,
            CommandKind::Shaped(crate::command::ShaperKind::Zv),
            CommandKind::ToZv,
        ] {
            let spec = DesignSpec { command, ..DesignSpec::default() };
            let alone = plan_detailed(&p, &spec, &x0).unwrap();
            let m = rig.single_move(&spec, &x0).unwrap();
            assert_eq!(m.schedule.legs.len(), 1);
            assert_eq!(m.schedule.command, alone.plan.command, "{command:?}");
            assert_eq!(m.schedule.legs[0].plan.as_ref(), Some(&alone.plan));
            assert_eq!(m.schedule.legs[0].detail.as_ref(), Some(&alone.detail));
            assert_eq!(m.sim.time(), 0.0);
        }
        // its design error is the command's, naming the setting and not a leg
        let spec = DesignSpec { dtau: 0.05, ..DesignSpec::default() };
        let err = rig.single_move(&spec, &x0).unwrap_err().to_string();
        assert_eq!(err, plan_detailed(&p, &spec, &x0).unwrap_err().to_string());
        assert!(err.contains("dtau = 0.05 s") && !err.contains("leg"), "{err}");
    }

    #[test]
    fn an_initial_state_of_another_length_is_an_error_not_a_panic() {
        let rig = Rig::new(&Params::default(), ModelKind::Linear, Tolerances::default()).unwrap();
        let c = Command::dwell(1.0);
        let err = rig.command(&c, &[0.0; 3]).unwrap_err();
        assert!(matches!(err, RunError::StateLength { len: 3, expected: 4 }), "{err}");
        assert!(err.to_string().contains("2 n + 2 = 4"), "{err}");
        assert!(matches!(rig.hold(0.5, &[0.0; 5]), Err(RunError::StateLength { len: 5, .. })));
        let legs = [Leg::Dwell { duration: 1.0 }];
        assert!(matches!(rig.maneuver(&legs, 0.0, &[0.0; 6]), Err(RunError::StateLength { .. })));
        // empty is rest
        assert_eq!(rig.command(&c, &[]).unwrap().state(), &[0.0; 4]);
    }
}
