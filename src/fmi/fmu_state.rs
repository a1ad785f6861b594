//! Saved FMU states (fmi2GetFMUstate, fmi2SetFMUstate, fmi2SerializeFMUstate, …).
//!
//! A state is everything that decides the future of an instance: its mode,
//! the parameters and input as set, the experiment, the time, and the
//! integrator's [`Snapshot`] (plant state, Ψ quadrature, proposed step, the
//! integrator's last step when it stands ahead of the communication point, and
//! the step lengths the linear model's exact stepper has met).
//! The designed command is not stored: it is a deterministic function of the
//! parameters, so restoring into an instance whose run was built from other
//! parameters designs it again, bit for bit the same. A maneuver script is
//! never run on restore (see `Instance::set_fmu_state`).
//!
//! Serialized form: postcard (a compact binary serde format: every f64 is its
//! 8 bytes, so NaN and ±Inf, which a parameter may hold before
//! initialization, come back bit for bit), tagged with the GUID so that a
//! state from another FMU or another version of this one is refused. A blob
//! is untrusted input: its size is bounded ([`MAX_STATE_BYTES`]) and
//! [`SavedState::check`] holds it to the rules of the calls that could have
//! produced it.

use super::error::FmuError;
use super::live::{LiveState, MAX_LIVE_VALUES};
use super::settings::{Inputs, Settings};
use super::state_machine::Mode;
use crate::sim::Snapshot;
use serde::{Deserialize, Serialize};

/// Largest serialized state accepted \[bytes\]. The largest state this unit writes is a
/// 30-mode run (63 values reported, and with the integrator ahead of them its own 63 and
/// 8 × 63 dense-output coefficients of DOP853) with a `maneuver` of `MAX_STRING_BYTES`: about
/// 8 KiB. A live command adds at most [`MAX_LIVE_VALUES`] values (a re-plan's amplitudes or
/// a live shaper's ramp history, 8 bytes each, and the shaper's last pieces). The bound
/// leaves room for growth and keeps a hostile length small.
pub const MAX_STATE_BYTES: usize = 64 * 1024 + 8 * MAX_LIVE_VALUES;

/// Longest simulated time since the start time a run may reach \[s\] (about 32 years).
/// At 1e9 s the resolution of an f64 time is 1.2e-7 s, still far below the integrator's
/// steps (1e-4 s and up for 30 modes), so the integration still advances; a saved time
/// beyond it cannot come from a DoStep and is refused.
/// The design layer's bound on a move is the same figure.
pub const MAX_HORIZON: f64 = crate::command::MAX_MOVE_SECONDS;

/// Tolerance of time comparisons, relative to `max(1, |t|)`.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// Start and stop time from fmi2SetupExperiment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Experiment {
    /// Start time \[s\]: the command starts here.
    pub start: f64,
    /// Stop time \[s\], if the importer defined one.
    pub stop: Option<f64>,
}

impl Experiment {
    /// The rules of fmi2SetupExperiment: a finite start, a finite stop ≥ start.
    pub fn check(start: f64, stop: Option<f64>) -> Result<Experiment, FmuError> {
        if !start.is_finite() {
            return Err(FmuError::Experiment { name: "startTime", value: start, allowed: "a finite time" });
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return Err(FmuError::Experiment {
                    name: "stopTime",
                    value: stop,
                    allowed: "a finite time >= startTime",
                });
            }
        }
        Ok(Experiment { start, stop })
    }
}

/// A complete copy of an instance's state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedState {
    /// GUID of the FMU that saved it.
    pub guid: String,
    /// The mode the instance was in.
    pub mode: Mode,
    /// Whether a Model Exchange instance saved it (else a Co-Simulation one).
    pub model_exchange: bool,
    /// The parameters as set.
    pub settings: Settings,
    /// The input as set.
    pub inputs: Inputs,
    /// Start and stop time.
    pub experiment: Experiment,
    /// The instance's time \[s\] (the end of the last step).
    pub time: f64,
    /// The integrator's state, once a run exists.
    pub snapshot: Option<Snapshot>,
    /// The live command's state (`command = target`, `joystick`), once a run exists.
    pub live: Option<LiveState>,
}

fn bad(what: impl Into<String>) -> FmuError {
    FmuError::Serialization(what.into())
}

impl SavedState {
    /// The serialized bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>, FmuError> {
        postcard::to_stdvec(self).map_err(|e| FmuError::Serialization(e.to_string()))
    }

    /// Reads serialized bytes, refusing a blob over [`MAX_STATE_BYTES`], one that does not
    /// decode completely, and a state saved by another FMU. The content is not checked
    /// here: see [`SavedState::check`].
    pub fn from_bytes(bytes: &[u8], guid: &str) -> Result<SavedState, FmuError> {
        if bytes.len() > MAX_STATE_BYTES {
            return Err(bad(format!(
                "it has {} bytes, more than the {MAX_STATE_BYTES} bytes a state of this FMU can have",
                bytes.len()
            )));
        }
        let (s, rest): (SavedState, &[u8]) =
            postcard::take_from_bytes(bytes).map_err(|e| bad(format!("{e} (not a state of this FMU)")))?;
        if s.guid != guid {
            return Err(bad(format!(
                "it was saved by the FMU with GUID {}, this one is {guid}",
                super::logger::abbreviate(&s.guid, 80)
            )));
        }
        if !rest.is_empty() {
            return Err(bad(format!("{} bytes follow the state", rest.len())));
        }
        Ok(s)
    }

    /// Holds the state to the rules of the calls that could have produced it: the
    /// experiment as fmi2SetupExperiment accepts it, the input as fmi2SetReal accepts it,
    /// strings as fmi2SetString accepts them, a time the instance can stand at in its mode
    /// (the start time before initialization ends; within the stop time and
    /// [`MAX_HORIZON`] after it), and an integrator state exactly when a run exists, at
    /// that time, with finite values. The parameters themselves are checked as
    /// fmi2ExitInitializationMode checks them when the state has a run (by designing it
    /// again, `Run::prepare`), and not at all before: fmi2Set* accepts any value then.
    pub fn check(&self) -> Result<(), FmuError> {
        Experiment::check(self.experiment.start, self.experiment.stop)
            .map_err(|e| bad(format!("its experiment is not one the FMU accepts: {e}")))?;
        for (name, value) in [
            ("u_acc_ext", self.inputs.u_acc_ext),
            ("x_target", self.inputs.x_target),
            ("v_demand", self.inputs.v_demand),
        ] {
            if !value.is_finite() {
                return Err(bad(format!("its input {name} = {value} is not a finite number")));
            }
        }
        self.settings.check().map_err(bad)?;
        let Experiment { start, stop } = self.experiment;
        let t = self.time;
        let tol = |x: f64| TIME_TOLERANCE * x.abs().max(1.0);
        if !t.is_finite() {
            return Err(bad(format!("its time {t} s is not finite")));
        }
        let interface = if self.model_exchange { "Model Exchange" } else { "Co-Simulation" };
        let mode_of_other = match self.mode {
            Mode::StepComplete => self.model_exchange,
            Mode::EventMode | Mode::ContinuousTimeMode => !self.model_exchange,
            _ => false,
        };
        if mode_of_other {
            return Err(bad(format!("it is in {}, which a {interface} instance never enters", self.mode)));
        }
        let importer = self.snapshot.as_ref().is_some_and(|s| s.importer.is_some());
        if importer && !self.model_exchange {
            return Err(bad("its simulation is integrated by the importer (Model Exchange), but a \
                            Co-Simulation instance saved it"));
        }
        let has_run = self.snapshot.is_some();
        if self.live.is_some() && !has_run {
            return Err(bad("it holds a live command's state but no simulation"));
        }
        if has_run && matches!(self.mode, Mode::EventMode | Mode::ContinuousTimeMode) && !importer {
            return Err(bad(format!(
                "it is in {} but its simulation has no Model Exchange state",
                self.mode
            )));
        }
        match self.mode {
            Mode::Instantiated if has_run => {
                return Err(bad("it is in the instantiated state but holds a simulation, which only \
                                initialization builds"));
            }
            Mode::StepComplete | Mode::EventMode | Mode::ContinuousTimeMode | Mode::Terminated
                if !has_run =>
            {
                return Err(bad(format!("it is in {} but holds no simulation", self.mode)));
            }
            Mode::Instantiated | Mode::InitializationMode if t != start => {
                return Err(bad(format!(
                    "it is in {} at t = {t} s, but before initialization ends the time is the \
                     start time {start} s",
                    self.mode
                )));
            }
            _ => {}
        }
        if t < start - tol(start) {
            return Err(bad(format!("its time {t} s is before the start time {start} s")));
        }
        // a Model Exchange importer's integrator may stand past the stop time
        if let Some(stop) = stop.filter(|_| !self.model_exchange) {
            if t > stop + tol(stop) {
                return Err(bad(format!("its time {t} s is past the stop time {stop} s")));
            }
        }
        let elapsed = t - start;
        if elapsed > MAX_HORIZON {
            return Err(bad(format!(
                "its time {t} s is {elapsed:e} s after the start time {start} s: a run of this FMU \
                 reaches at most {MAX_HORIZON:e} s"
            )));
        }
        if let Some(s) = &self.snapshot {
            // a simulation exists only after fmi2ExitInitializationMode accepted the parameters
            let r = self.settings.resolve()?;
            r.params.validate()?;
            r.tolerances.validate()?;
            if s.y.len() != r.x0.len() + 1 {
                return Err(bad(format!(
                    "its simulation has {} values, a plant of n_modes = {} has {} (and the Ψ quadrature)",
                    s.y.len(),
                    r.params.n_modes,
                    r.x0.len()
                )));
            }
            // the run's clock counts from the start time: DoStep advances it to t - start
            if !(s.t.is_finite() && (s.t - elapsed).abs() <= tol(t)) {
                return Err(bad(format!(
                    "its simulation stands at {} s after the start, but its time {t} s is {elapsed} s \
                     after the start time",
                    s.t
                )));
            }
        }
        Ok(())
    }
}
