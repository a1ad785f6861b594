//! One FMU instance: its state in the FMI state machine, the parameters and
//! input as set, the run built at initialization and the FMU states it
//! handed out. Every method is one FMI call's body, in plain Rust with a
//! typed error; the boundary (`super::boundary`) has already checked that
//! the call is allowed in the current [`Mode`] and turns the result into an
//! `fmi2Status`. Instances share nothing: several in one process are
//! independent.

use super::description;
use super::error::FmuError;
use super::fmu_state::{Experiment, MAX_HORIZON, SavedState, TIME_TOLERANCE};
use super::logger::{Category, Logger};
use super::model_exchange;
use super::run::{Run, Signal};
use super::settings::{Inputs, MAX_STRING_BYTES, Settings};
use super::state_machine::{Call, Mode, Version};
use super::variables::{
    Access, Causality, FIRST_SIGNAL, LAST_REFERENCE, Type, Variability, Variable, by_reference,
};
use crate::registry::{InputDrive, Value};
use std::ffi::c_void;

/// Longest communication step fmi2DoStep accepts \[s\]. A step's work grows with its length
/// (the integrator follows oscillations of 0.1 s and shorter), and a step of 1e300 s would
/// never end: a step of 1000 s costs about 3 s with 30
/// modes, and no co-simulation of a crane move needs a longer communication step.
pub const MAX_STEP_SIZE: f64 = 1000.0;

/// The distance from `t` to the next larger f64 in magnitude: the resolution of the time at `t`.
fn resolution(t: f64) -> f64 {
    let a = t.abs();
    f64::from_bits(a.to_bits() + 1) - a
}

/// The interface an instance was created for (fmi2Instantiate's `fmuType`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    /// The unit integrates itself: fmi2DoStep.
    CoSimulation,
    /// The importer integrates the continuous states: fmi2GetDerivatives and time events.
    ModelExchange,
}

/// What fmi2NewDiscreteStates reports (fmi2EventInfo).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventInfo {
    /// The time of the next time event (a switch of the command, a level change), if any.
    pub next_event_time: Option<f64>,
}

/// An FMU instance (what `fmi2Component` points to).
pub struct Instance {
    pub(crate) logger: Logger,
    pub(crate) mode: Mode,
    interface: Interface,
    name: String,
    resource_location: String,
    settings: Settings,
    inputs: Inputs,
    experiment: Experiment,
    /// The instance's time: the end of the last step as the importer gave it \[s\].
    time: f64,
    run: Option<Run>,
    /// FMU states handed out, owned here; the importer holds their addresses. Boxed so that
    /// an address stays valid when the vector grows.
    #[allow(clippy::vec_box)]
    states: Vec<Box<SavedState>>,
    /// The strings the last fmi2GetString handed out (valid until the next call).
    strings: Vec<std::ffi::CString>,
    /// Whether the current call logged a warning (it then returns fmi2Warning).
    pub(crate) warned: bool,
    /// Whether the importer was told, once, that the states of the modes beyond n_modes stay 0.
    told_beyond_the_plant: bool,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("mode", &self.mode)
            .field("time", &self.time)
            .finish_non_exhaustive()
    }
}

impl Instance {
    /// A new instance in [`Mode::Instantiated`] with every variable at its start value.
    pub fn new(name: &str, resource_location: &str, logger: Logger, interface: Interface) -> Self {
        Instance {
            logger,
            mode: Mode::Instantiated,
            interface,
            name: name.to_string(),
            resource_location: resource_location.to_string(),
            settings: Settings::default(),
            inputs: Inputs::default(),
            experiment: Experiment::default(),
            time: 0.0,
            run: None,
            states: Vec::new(),
            strings: Vec::new(),
            warned: false,
            told_beyond_the_plant: false,
        }
    }

    /// The instance name given at instantiation.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The resource location given at instantiation (`file:///…/resources`).
    pub fn resource_location(&self) -> &str {
        &self.resource_location
    }

    /// The instance's time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The current run, once initialization has built it.
    pub fn run(&self) -> Option<&Run> {
        self.run.as_ref()
    }

    fn enter(&mut self, mode: Mode) {
        if self.mode != mode {
            let from = self.mode;
            self.logger.event(|| format!("{from} -> {mode}"));
            self.mode = mode;
        }
    }

    /// fmi2SetupExperiment (and the experiment of fmi3EnterInitializationMode).
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), FmuError> {
        let experiment = Experiment::check(start, stop)?;
        if let Some(tol) = tolerance {
            // unused, but a relative tolerance that is not a positive number cannot be meant
            if !(tol.is_finite() && tol > 0.0) {
                return Err(FmuError::Experiment {
                    name: "tolerance",
                    value: tol,
                    allowed: "a finite relative tolerance > 0 (or toleranceDefined = false)",
                });
            }
            let rtol = self.settings.rtol()?;
            self.logger.event(|| {
                format!(
                    "tolerance = {tol} of the experiment is not used: the integrator's \
                     relative tolerance is the parameter rtol = {rtol}"
                )
            });
        }
        self.experiment = experiment;
        self.time = start;
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        self.enter(Mode::InitializationMode);
        Ok(())
    }

    /// Builds the run (designs the command) if the parameters have not changed since it was built.
    fn ensure_run(&mut self) -> Result<&mut Run, FmuError> {
        let run = match self.run.take() {
            Some(run) => run,
            None => {
                self.check_interface(&self.settings)?;
                let script_log = |m: &str| self.logger.log(Category::Script, m);
                let mut run =
                    Run::prepare(&self.settings, &self.inputs, &self.resource_location, &script_log)?;
                run.t_start = self.experiment.start;
                self.log_design(&run);
                run
            }
        };
        self.run = Some(run);
        self.log_warning();
        let missing = self.not_initialized("the simulation");
        self.run.as_mut().ok_or(missing)
    }

    /// `call`, an FMI 2.0 function, as this instance's FMI version names it (for messages).
    fn named(&self, call: Call) -> Call {
        self.version().call(call)
    }

    /// The FMI version the instance was created through.
    pub fn version(&self) -> Version {
        self.logger.version()
    }

    /// The error of a read of `what` that needs the run when there is none: before
    /// initialization, or after one that failed.
    fn not_initialized(&self, what: &'static str) -> FmuError {
        if self.mode == Mode::Instantiated {
            FmuError::BeforeInitialization { what, exit: self.named(Call::ExitInitializationMode) }
        } else {
            FmuError::NotInitialized { what, reset: self.named(Call::Reset) }
        }
    }

    /// The live commands re-plan and shape at communication points: Model Exchange has none
    /// (the importer integrates), so they need Co-Simulation.
    fn check_interface(&self, settings: &Settings) -> Result<(), FmuError> {
        let input = settings.resolve()?.input;
        if self.interface == Interface::ModelExchange
            && matches!(input, InputDrive::Target | InputDrive::Joystick)
        {
            let name = if input == InputDrive::Target { "target" } else { "joystick" };
            return Err(FmuError::setting(
                "command",
                name,
                format!(
                    "a command that Model Exchange can run: target and joystick re-plan and shape \
                     at communication points, so they need Co-Simulation ({})",
                    self.version().instantiation(false)
                ),
            ));
        }
        Ok(())
    }

    /// A call may change the run or the inputs: the signals a read forms are formed again.
    pub(crate) fn changing(&mut self) {
        if let Some(run) = self.run.as_mut() {
            run.changed();
        }
    }

    /// Logs the run's pending warning (a re-plan that failed) and marks the call as warned.
    fn log_warning(&mut self) {
        if let Some(w) = self.run.as_mut().and_then(|r| r.warning.take()) {
            self.logger.log(Category::StatusWarning, &w);
            self.warned = true;
        }
    }

    /// `command = target` after initialization: a changed `x_target` re-plans at the
    /// communication point before any output is read or the step is taken.
    ///
    /// Inline, the test for a live target or a pending warning; out of line, what they do.
    #[inline]
    fn settle(&mut self) {
        if matches!(self.mode, Mode::StepComplete) && self.run.as_ref().is_some_and(Run::settles) {
            self.settle_run();
        }
    }

    /// What [`Instance::settle`] found to do: the target's re-plan or correction, and the log
    /// of a pending warning (out of line: inlined, it made every DoStep and GetReal save and
    /// restore registers for work they seldom have).
    #[inline(never)]
    fn settle_run(&mut self) {
        if let Some(run) = self.run.as_mut() {
            run.settle(&self.inputs);
        }
        self.log_warning();
    }

    fn log_design(&self, run: &Run) {
        self.logger.event(|| match &run.plan {
            Some(_) => format!(
                "command designed: T = {} s, t_a = {} s, dtau = {} s, {} steps A = {:?} m/s2; \
                 omega_n = {:?} rad/s",
                run.duration(),
                run.accel_end(),
                run.dtau(),
                run.amplitudes().len(),
                run.amplitudes(),
                run.omega_n
            ),
            None => format!("external command: the jib follows u_acc_ext; omega_n = {:?} rad/s", run.omega_n),
        });
        // a stop time before the move's end: the run will stop mid-move, and its vib_amp is not
        // the residual of the move
        if let (Some(_), Some(stop)) = (&run.plan, self.experiment.stop) {
            let end = self.experiment.start + run.duration();
            if stop < end {
                self.logger.log(
                    Category::StatusWarning,
                    &format!(
                        "stop time {stop} s ({}'s stopTime) ends before the move does: T = {} s \
                         from start time {} s, so the move ends at {end} s; the outputs at the stop time \
                         are mid-move (vib_amp is not the move's residual)",
                        self.named(Call::SetupExperiment),
                        run.duration(),
                        self.experiment.start
                    ),
                );
            }
        }
    }

    /// fmi2ExitInitializationMode: designs the command and starts the simulation; a Model
    /// Exchange instance then stands in event mode at the start time, its first event.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        let interface = self.interface;
        let start = self.experiment.start;
        let run = self.ensure_run()?;
        match interface {
            Interface::CoSimulation => self.enter(Mode::StepComplete),
            Interface::ModelExchange => {
                run.event(0.0, TIME_TOLERANCE * start.abs().max(1.0));
                self.enter(Mode::EventMode);
            }
        }
        Ok(())
    }

    /// The interface this instance was created for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        self.enter(Mode::Terminated);
        Ok(())
    }

    /// fmi2Reset: back to [`Mode::Instantiated`], every variable at its start value.
    /// Saved FMU states and the logging settings are kept.
    pub fn reset(&mut self) -> Result<(), FmuError> {
        self.settings = Settings::default();
        self.inputs = Inputs::default();
        self.experiment = Experiment::default();
        self.time = 0.0;
        self.run = None;
        self.enter(Mode::Instantiated);
        Ok(())
    }

    fn variable(vr: u32, requested: &'static str) -> Result<&'static Variable, FmuError> {
        let v = by_reference(vr).ok_or(FmuError::UnknownReference { vr, last: LAST_REFERENCE as usize })?;
        let ok = matches!(
            (v.ty(), requested),
            (Type::Real(_), "Real")
                | (Type::Integer { .. } | Type::Enumeration(_), "Integer")
                | (Type::Boolean, "Boolean")
                | (Type::String, "String")
        );
        if ok { Ok(v) } else { Err(Self::wrong_type(v, requested)) }
    }

    fn wrong_type(v: &Variable, requested: &'static str) -> FmuError {
        FmuError::WrongType { vr: v.vr, name: v.name.into(), actual: v.ty().api_name(), requested }
    }

    /// The run the outputs are read from; built in initialization mode.
    fn run_for(&mut self, v: &Variable) -> Result<&Run, FmuError> {
        if self.mode == Mode::InitializationMode {
            self.ensure_run()?;
        }
        self.settle();
        match &self.run {
            Some(run) => Ok(run),
            None => Err(self.not_initialized(v.name)),
        }
    }

    /// The parameter value of `v` as set.
    fn setting(&self, at: usize) -> Result<&Value, FmuError> {
        self.settings
            .get(at)
            .ok_or(FmuError::UnknownReference { vr: at as u32, last: LAST_REFERENCE as usize })
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmuError> {
        // a changed x_target re-plans before any output is read, the fast path's included
        self.settle();
        // how many values the fast path read: the checked path below goes on from there
        let mut read = 0;
        if let (Some(run), false) = (&self.run, self.mode == Mode::InitializationMode) {
            // the common case, outputs of an initialized run: a signal is a copy from the
            // signals formed once after the last change, another output its getter; anything
            // else is read below, with the checks
            if let (Ok(all), Ok(values)) =
                (<&[u32; Signal::COUNT]>::try_from(vrs), <&mut [f64; Signal::COUNT]>::try_from(&mut *out))
            {
                // all at once (no early exit): a few 4-wide operations, not a call
                if all.iter().zip(&ALL_SIGNALS).fold(0, |off, (vr, signal)| off | (vr ^ signal)) == 0 {
                    // every signal in the order of the XML (as an importer reads its outputs):
                    // one copy of a length the compiler knows
                    *values = *run.signals(&self.inputs);
                    return Ok(());
                }
            }
            if let Some(start) = consecutive_signals(vrs) {
                // signals in the order of the XML: one copy
                out[..vrs.len()].copy_from_slice(&run.signals(&self.inputs)[start..start + vrs.len()]);
                return Ok(());
            }
            let mut signals = None;
            for (vr, o) in vrs.iter().zip(out.iter_mut()) {
                let place = vr.wrapping_sub(FIRST_SIGNAL) as usize;
                if place < Signal::COUNT {
                    *o = signals.get_or_insert_with(|| run.signals(&self.inputs))[place];
                } else if let Some(Variable { access: Access::Real { get, .. }, element, .. }) =
                    by_reference(*vr)
                {
                    *o = get(run, &self.inputs, *element);
                } else {
                    break;
                }
                read += 1;
            }
            if read == vrs.len() {
                return Ok(());
            }
        }
        for (vr, o) in vrs.iter().zip(out.iter_mut()).skip(read) {
            let v = Self::variable(*vr, "Real")?;
            *o = match v.access {
                Access::Setting(at) => match self.setting(at)? {
                    Value::Real(x) => *x,
                    _ => return Err(Self::wrong_type(v, "Real")),
                },
                Access::Input { get, .. } => get(&self.inputs),
                Access::Real { get, .. } => {
                    self.run_for(v)?;
                    match &self.run {
                        Some(run) => get(run, &self.inputs, v.element),
                        None => return Err(self.not_initialized(v.name)),
                    }
                }
                Access::Integer { .. } | Access::Enumeration { .. } | Access::Boolean { .. } => {
                    return Err(Self::wrong_type(v, "Real"));
                }
                Access::Time => self.time,
            };
        }
        Ok(())
    }

    /// fmi2GetInteger (Integers and Enumerations).
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmuError> {
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            let v = Self::variable(*vr, "Integer")?;
            *o = match v.access {
                Access::Setting(at) => match self.setting(at)? {
                    Value::Integer(i) => *i,
                    _ => return Err(Self::wrong_type(v, "Integer")),
                },
                Access::Integer { get, .. } => get(self.run_for(v)?, v.element),
                Access::Enumeration { get, .. } => get(self.run_for(v)?),
                Access::Input { .. } | Access::Real { .. } | Access::Boolean { .. } | Access::Time => {
                    return Err(Self::wrong_type(v, "Integer"));
                }
            };
        }
        Ok(())
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<(), FmuError> {
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            let v = Self::variable(*vr, "Boolean")?;
            if let Access::Boolean { get } = v.access {
                self.run_for(v)?;
                *o = match &self.run {
                    Some(run) => get(run, &self.inputs),
                    None => return Err(self.not_initialized(v.name)),
                };
                continue;
            }
            *o = match (v.access, v.access_setting().and_then(|at| self.settings.get(at))) {
                (Access::Setting(_), Some(Value::Boolean(b))) => *b,
                _ => return Err(Self::wrong_type(v, "Boolean")),
            };
        }
        Ok(())
    }

    /// Checks that `v` may be set now.
    fn check_settable(&self, v: &Variable) -> Result<(), FmuError> {
        let refuse = |when: &str, why: String| {
            Err(FmuError::NotSettable { name: v.name.into(), when: when.into(), why })
        };
        if let Some(k) = model_exchange::state_of(v) {
            return self.check_state_settable(v, k);
        }
        match (v.causality, v.variability, self.mode) {
            (Causality::Output, ..) => refuse("at all", "it is an output, computed by the FMU".into()),
            (Causality::Local, ..) => match v.derivative_of.and_then(by_reference) {
                Some(state) => refuse(
                    "at all",
                    format!(
                        "it is the derivative of the continuous state {}, computed by the FMU (read by {})",
                        state.name,
                        self.named(Call::GetDerivatives)
                    ),
                ),
                None => refuse("at all", "it is a local variable, computed by the FMU".into()),
            },
            (Causality::Independent, ..) => {
                refuse("at all", "it is the independent variable, the time, which the steps advance".into())
            }
            (Causality::CalculatedParameter, ..) => {
                refuse("at all", "it is a calculated parameter, computed by the FMU at initialization".into())
            }
            (
                Causality::Parameter,
                Variability::Fixed,
                Mode::StepComplete | Mode::EventMode | Mode::ContinuousTimeMode,
            ) => refuse(
                "after initialization",
                format!(
                    "it is a fixed parameter, set before {} (call {} to change it)",
                    self.named(Call::ExitInitializationMode),
                    self.named(Call::Reset)
                ),
            ),
            (Causality::Parameter | Causality::Input, ..) => Ok(()),
        }
    }

    /// A continuous state (`theta`, `q[k]`, …, `psi_integral`, state `k`) is set like element
    /// `k` of fmi2SetContinuousStates: by a Model Exchange instance, in the modes its FMI
    /// version allows a state to be set in ([`Version::sets_states_in`]). In Co-Simulation it
    /// is an output of the unit's own integration.
    fn check_state_settable(&self, v: &Variable, k: usize) -> Result<(), FmuError> {
        let version = self.version();
        let modes = version.sets_states_in();
        let set_real = self.named(Call::SetReal);
        if self.interface == Interface::CoSimulation {
            return Err(FmuError::NotSettable {
                name: v.name.into(),
                when: "in Co-Simulation".into(),
                why: format!(
                    "it is {} of the co-simulation, which the FMU integrates itself; in Model \
                     Exchange ({}) it is continuous state {k}, which {set_real} sets in {}",
                    if v.causality == Causality::Output { "an output" } else { "a local variable" },
                    version.instantiation(true),
                    modes.describe()
                ),
            });
        }
        if modes.contains(self.mode) {
            return Ok(());
        }
        let before = if matches!(self.mode, Mode::Instantiated | Mode::InitializationMode) {
            "; its initial value is calculated at initialization (from theta_0, theta_dot_0 and q1_0)"
        } else {
            ""
        };
        Err(FmuError::NotSettable {
            name: v.name.into(),
            when: format!("in {}", self.mode),
            why: format!(
                "it is continuous state {k}, which {} lets {set_real} set in {} only ({}){before}",
                version.standard(),
                modes.describe(),
                version.state_setting_rule()
            ),
        })
    }

    /// A parameter changed: before initialization ends the run is designed anew;
    /// in step mode only `rtol` (the one tunable parameter) can change.
    fn parameter_changed(&mut self) -> Result<(), FmuError> {
        if matches!(self.mode, Mode::StepComplete | Mode::EventMode | Mode::ContinuousTimeMode) {
            let rtol = self.settings.rtol()?;
            if let Some(run) = self.run.as_mut() {
                if run.settings.rtol()? != rtol {
                    run.set_rtol(rtol)?;
                }
            }
        } else {
            self.run = None;
        }
        Ok(())
    }

    /// Sets parameter `v` to `x` (of the parameter's type), designing anew as
    /// [`Self::parameter_changed`] says; a refused change leaves the old value.
    fn set_setting(&mut self, v: &Variable, x: Value, requested: &'static str) -> Result<(), FmuError> {
        self.check_settable(v)?;
        let Access::Setting(at) = v.access else {
            return Err(Self::wrong_type(v, requested));
        };
        let old = self.settings.set(at, x).ok_or_else(|| Self::wrong_type(v, requested))?;
        if let Err(e) = self.parameter_changed() {
            self.settings.set(at, old);
            return Err(e);
        }
        Ok(())
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        for (vr, &x) in vrs.iter().zip(values) {
            let v = Self::variable(*vr, "Real")?;
            if let Some(k) = model_exchange::state_of(v) {
                self.set_state(v, k, x)?;
                continue;
            }
            match v.access {
                Access::Input { set, .. } => {
                    self.check_settable(v)?;
                    if !x.is_finite() {
                        return Err(FmuError::Input { name: v.name, value: x });
                    }
                    set(&mut self.inputs, x);
                }
                _ => self.set_setting(v, Value::Real(x), "Real")?,
            }
        }
        Ok(())
    }

    /// fmi2SetReal on continuous state `k` (`v`): the integrator's state, as element `k` of
    /// fmi2SetContinuousStates sets it (Model Exchange, [`Self::check_state_settable`]).
    fn set_state(&mut self, v: &Variable, k: usize, x: f64) -> Result<(), FmuError> {
        self.check_settable(v)?;
        if !x.is_finite() {
            return Err(FmuError::StateNotFinite { index: k, name: model_exchange::state_name(k), value: x });
        }
        let t = self.time - self.experiment.start;
        let inputs = self.inputs.clone();
        let run = self.model_exchange(self.named(Call::SetReal).name())?;
        run.set_state(t, k, x);
        let beyond = x != 0.0 && run.beyond_the_plant(k);
        run.check_outputs(&inputs, "the continuous state the importer set")?;
        if beyond {
            self.tell_beyond_the_plant(k, x);
        }
        Ok(())
    }

    /// A nonzero value set on a state of a mode the plant does not have: said once per
    /// instance (a finite-difference Jacobian perturbs every state), never silently dropped.
    #[cold]
    fn tell_beyond_the_plant(&mut self, k: usize, x: f64) {
        if std::mem::replace(&mut self.told_beyond_the_plant, true) {
            return;
        }
        let n = self.run.as_ref().map_or(0, |r| r.sim.plant().n());
        self.logger.log(
            Category::StatusWarning,
            &format!(
                "{} = {x} belongs to a sloshing mode beyond n_modes = {n}: the plant has no such mode, \
                 so the state stays 0 and its derivative is 0 (said once per instance)",
                model_exchange::state_name(k)
            ),
        );
        self.warned = true;
    }

    /// fmi2SetInteger (Integers and Enumerations).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmuError> {
        for (vr, &x) in vrs.iter().zip(values) {
            let v = Self::variable(*vr, "Integer")?;
            self.set_setting(v, Value::Integer(x), "Integer")?;
        }
        Ok(())
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        for (vr, &x) in vrs.iter().zip(values) {
            let v = Self::variable(*vr, "Boolean")?;
            self.set_setting(v, Value::Boolean(x), "Boolean")?;
        }
        Ok(())
    }

    /// fmi2GetString: the strings stay valid until the next call of this instance.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<&[std::ffi::CString], FmuError> {
        self.strings.clear();
        for vr in vrs {
            let v = Self::variable(*vr, "String")?;
            let text = match v.access_setting().and_then(|at| self.settings.get(at)) {
                Some(Value::String(text)) => text,
                _ => return Err(Self::wrong_type(v, "String")),
            };
            // the settings refuse a NUL inside (registry: Kind::Text), so only a state restored
            // from an edited blob could carry one: refused, never read as ""
            let c = std::ffi::CString::new(text.as_str()).map_err(|_| FmuError::Setting {
                name: v.name,
                value: format!("{text:?}"),
                allowed: "text without a NUL character".into(),
            })?;
            self.strings.push(c);
        }
        Ok(&self.strings)
    }

    /// fmi2SetString.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmuError> {
        for (vr, x) in vrs.iter().zip(values) {
            let v = Self::variable(*vr, "String")?;
            self.check_settable(v)?;
            if x.len() > MAX_STRING_BYTES {
                return Err(FmuError::TooLong {
                    name: v.name.to_string(),
                    len: x.len(),
                    max: MAX_STRING_BYTES,
                });
            }
            self.set_setting(v, Value::String(x.to_string()), "String")?;
        }
        Ok(())
    }

    /// fmi2DoStep: integrates from `t` to `t + h`. Allocates nothing.
    ///
    /// Every argument is checked for finiteness explicitly (`inf > inf` is false, so a
    /// comparison alone lets infinities through), the step must be at most
    /// [`MAX_STEP_SIZE`] and must move the time in floating point, and the run may not go
    /// past the stop time or [`MAX_HORIZON`] after the start time.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        if !self.step_passes(t, h) {
            self.check_step(t, h)?;
        }
        self.settle();
        let Some(run) = self.run.as_mut() else {
            return Err(self.not_initialized("the simulation"));
        };
        let end = t + h;
        run.advance_to(end - self.experiment.start, &self.inputs)?;
        // the outputs of the step formed here (the read that follows copies them) and checked
        run.check_outputs(&self.inputs, "the end of the communication step")?;
        self.time = end;
        Ok(())
    }

    /// Whether a step from `t` over `h` passes every test of [`Instance::check_step`], in one
    /// test that a step which passes them all passes (the common case: a comparison with a
    /// NaN is false, and a finite `t` and `h` ≤ `MAX_STEP_SIZE` make every sum finite).
    #[inline(always)]
    fn step_passes(&self, t: f64, h: f64) -> bool {
        let end = t + h;
        let before_stop = match self.experiment.stop {
            Some(stop) => end <= stop + TIME_TOLERANCE * stop.abs().max(1.0),
            None => true,
        };
        t.abs() < f64::INFINITY
            && h > 0.0
            && h <= MAX_STEP_SIZE
            && (t - self.time).abs() <= TIME_TOLERANCE * t.abs().max(1.0)
            && end > t
            && end > self.time
            && before_stop
            && end - self.experiment.start <= MAX_HORIZON
    }

    /// The tests of a step from `t` over `h`, one by one, each with its own message: the
    /// communication point and the step size finite, the step within `MAX_STEP_SIZE`, starting
    /// where the last one ended, moving the time on, ending by the stop time and within the
    /// horizon.
    #[inline(never)]
    fn check_step(&self, t: f64, h: f64) -> Result<(), FmuError> {
        if !t.is_finite() {
            return Err(FmuError::CommunicationPointNotFinite(t));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(FmuError::StepSize(h));
        }
        if h > MAX_STEP_SIZE {
            return Err(FmuError::StepTooLong { h, max: MAX_STEP_SIZE });
        }
        let off = (t - self.time).abs();
        if off.is_nan() || off > TIME_TOLERANCE * t.abs().max(1.0) {
            return Err(FmuError::CommunicationPoint { given: t, expected: self.time });
        }
        let end = t + h;
        // t, h and the time are finite here, so these comparisons mean what they say
        if end <= t || end <= self.time {
            return Err(FmuError::NoProgress { t, h, resolution: resolution(t) });
        }
        if let Some(stop) = self.experiment.stop {
            if end > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return Err(FmuError::PastStop { end, stop, experiment: self.named(Call::SetupExperiment) });
            }
        }
        let start = self.experiment.start;
        if end - start > MAX_HORIZON {
            return Err(FmuError::Horizon { end, start, max: MAX_HORIZON });
        }
        Ok(())
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.time
    }

    // ---- Model Exchange ----

    /// The run of a Model Exchange instance (`call` names the function for the message).
    fn model_exchange(&mut self, what: &'static str) -> Result<&mut Run, FmuError> {
        self.check_model_exchange(what)?;
        if self.mode == Mode::InitializationMode {
            self.ensure_run()?;
        }
        let missing = self.not_initialized(what);
        self.run.as_mut().ok_or(missing)
    }

    /// Refuses `what`, a Model Exchange function or value, on a Co-Simulation instance.
    pub fn check_model_exchange(&self, what: &'static str) -> Result<(), FmuError> {
        if self.interface == Interface::ModelExchange {
            Ok(())
        } else {
            Err(FmuError::NotModelExchange { what, instantiate: self.version().instantiation(true) })
        }
    }

    /// fmi2SetTime: the importer's integrator stands at `t`.
    pub fn set_time(&mut self, t: f64) -> Result<(), FmuError> {
        // an integrator may evaluate the derivatives past the stop time (CVODE steps over its
        // output time and interpolates back), so only the run's horizon bounds the time
        let start = self.experiment.start;
        if !t.is_finite() || t < start || t - start > MAX_HORIZON {
            return Err(FmuError::Time { call: self.named(Call::SetTime), t, start, max: MAX_HORIZON });
        }
        self.model_exchange(self.named(Call::SetTime).name())?.place_time(t - start);
        self.time = t;
        Ok(())
    }

    /// fmi2SetContinuousStates (`STATES` finite values in the order of the XML's
    /// `<Derivatives>`).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), FmuError> {
        model_exchange::check_len(x.len(), "the continuous-state array")?;
        if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(FmuError::StateNotFinite { index, name: model_exchange::state_name(index), value });
        }
        let t = self.time - self.experiment.start;
        let inputs = self.inputs.clone();
        let run = self.model_exchange(self.named(Call::SetContinuousStates).name())?;
        run.place(t, x);
        let beyond = x.iter().enumerate().find(|&(k, &v)| v != 0.0 && run.beyond_the_plant(k));
        run.check_outputs(&inputs, "the continuous states the importer set")?;
        if let Some((k, &v)) = beyond {
            self.tell_beyond_the_plant(k, v);
        }
        Ok(())
    }

    /// fmi2GetContinuousStates.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> Result<(), FmuError> {
        model_exchange::check_len(out.len(), "the continuous-state array")?;
        self.model_exchange("the continuous states")?.continuous_states(out);
        Ok(())
    }

    /// fmi2GetDerivatives.
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> Result<(), FmuError> {
        model_exchange::check_len(out.len(), "the derivative array")?;
        let inputs = self.inputs.clone();
        let run = self.model_exchange("the derivatives")?;
        run.derivatives(&inputs, out);
        match out.iter().position(|d| !d.is_finite()) {
            None => Ok(()),
            Some(k) => Err(FmuError::OutputNotFinite {
                name: format!("der({})", model_exchange::state_name(k)),
                value: out[k],
                t: run.sim.time(),
                when: "the continuous states the importer set",
            }),
        }
    }

    /// fmi2GetNominalsOfContinuousStates ([`model_exchange::NOMINALS`]).
    pub fn get_nominals(&mut self, out: &mut [f64]) -> Result<(), FmuError> {
        model_exchange::check_len(out.len(), "the nominal array")?;
        self.check_model_exchange("the nominals of the continuous states")?;
        out.copy_from_slice(&model_exchange::NOMINALS);
        Ok(())
    }

    /// fmi2GetEventIndicators: this unit has none; only an empty array is accepted.
    pub fn get_event_indicators(&mut self, n: usize) -> Result<(), FmuError> {
        if n != 0 {
            return Err(FmuError::EventIndicators { given: n });
        }
        self.model_exchange("the event indicators").map(|_| ())
    }

    /// fmi2EnterEventMode.
    pub fn enter_event_mode(&mut self) -> Result<(), FmuError> {
        self.model_exchange(self.named(Call::EnterEventMode).name())?;
        self.enter(Mode::EventMode);
        Ok(())
    }

    /// fmi2NewDiscreteStates: the event at the current time. The piece of the command and
    /// the plant in force from now on are chosen; no state jumps, so one call settles it.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, FmuError> {
        let start = self.experiment.start;
        let t = self.time - start;
        let slack = TIME_TOLERANCE * self.time.abs().max(1.0);
        let next = self.model_exchange(self.named(Call::NewDiscreteStates).name())?.event(t, slack);
        let info = EventInfo { next_event_time: next.map(|n| start + n) };
        self.logger.event(|| match info.next_event_time {
            Some(n) => format!("event at t = {} s; next time event at {n} s", self.time),
            None => format!("event at t = {} s; no further time event", self.time),
        });
        Ok(info)
    }

    /// fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), FmuError> {
        self.model_exchange(self.named(Call::EnterContinuousTimeMode).name())?;
        self.enter(Mode::ContinuousTimeMode);
        Ok(())
    }

    /// fmi2CompletedIntegratorStep: nothing to do (no state events, no dynamic state
    /// selection); never asks for an event and never terminates.
    pub fn completed_integrator_step(&mut self) -> Result<(), FmuError> {
        self.model_exchange(self.named(Call::CompletedIntegratorStep).name()).map(|_| ())
    }

    // ---- FMU states ----

    fn save(&self) -> SavedState {
        SavedState {
            guid: description::guid().to_string(),
            mode: self.mode,
            model_exchange: self.interface == Interface::ModelExchange,
            settings: self.settings.clone(),
            inputs: self.inputs.clone(),
            experiment: self.experiment,
            time: self.time,
            snapshot: self.run.as_ref().map(|r| r.sim.snapshot()),
            live: self.run.as_ref().and_then(Run::live_state),
        }
    }

    /// Puts the instance into state `s`, or leaves it as it was and says why not.
    ///
    /// A state with a simulation needs its command: the run of this instance when it was
    /// built from the same parameters (bit for bit), else one designed again from the
    /// state's parameters, which then pass every check of fmi2ExitInitializationMode.
    /// Designing again never runs a maneuver script: a script reads files and runs code,
    /// and a state is data, which an edited blob must not turn into code. So a state with
    /// a simulation driven by a script restores only into an instance initialized with
    /// that same script and parameters (such as the one that saved it).
    fn restore(&mut self, s: &SavedState) -> Result<(), FmuError> {
        s.check()?;
        if s.model_exchange != (self.interface == Interface::ModelExchange) {
            let name = |me: bool| if me { "Model Exchange" } else { "Co-Simulation" };
            return Err(FmuError::Serialization(format!(
                "the state was saved by a {} instance, and this one is {}: a state restores into \
                 an instance of the same interface",
                name(s.model_exchange),
                name(!s.model_exchange)
            )));
        }
        match &s.snapshot {
            None => self.run = None,
            Some(snapshot) => {
                let reuse = self.run.as_ref().is_some_and(|r| same_settings(&r.settings, &s.settings));
                if reuse {
                    if let Some(run) = self.run.as_mut() {
                        run.restore(snapshot, s.live.as_ref())?;
                    }
                } else {
                    let maneuver = s.settings.maneuver()?;
                    if !maneuver.is_empty() {
                        return Err(FmuError::RestoreScript(
                            super::logger::abbreviate(maneuver, 200).into_owned(),
                        ));
                    }
                    // no script runs here (refused above), so nothing can print
                    let script_log = |m: &str| self.logger.log(Category::Script, m);
                    self.check_interface(&s.settings)?;
                    let mut run = Run::prepare(&s.settings, &s.inputs, &self.resource_location, &script_log)?;
                    run.t_start = s.experiment.start;
                    run.restore(snapshot, s.live.as_ref())?;
                    self.log_design(&run);
                    self.run = Some(run);
                }
            }
        }
        self.settings = s.settings.clone();
        self.inputs = s.inputs.clone();
        self.experiment = s.experiment;
        self.time = s.time;
        self.enter(s.mode);
        Ok(())
    }

    fn index_of(&self, state: *const c_void) -> Result<usize, FmuError> {
        self.states
            .iter()
            .position(|b| std::ptr::eq(&**b as *const SavedState as *const c_void, state))
            .ok_or(FmuError::UnknownState(state as *const ()))
    }

    fn hand_out(&mut self, s: SavedState) -> *mut c_void {
        let b = Box::new(s);
        let ptr = &*b as *const SavedState as *mut c_void;
        self.states.push(b);
        ptr
    }

    /// fmi2GetFMUstate: a new state, or `existing` overwritten.
    pub fn get_fmu_state(&mut self, existing: *mut c_void) -> Result<*mut c_void, FmuError> {
        let saved = self.save();
        if existing.is_null() {
            Ok(self.hand_out(saved))
        } else {
            let i = self.index_of(existing)?;
            *self.states[i] = saved;
            Ok(existing)
        }
    }

    /// fmi2SetFMUstate.
    pub fn set_fmu_state(&mut self, state: *const c_void) -> Result<(), FmuError> {
        let i = self.index_of(state)?;
        let s = (*self.states[i]).clone();
        self.restore(&s)
    }

    /// fmi2FreeFMUstate.
    pub fn free_fmu_state(&mut self, state: *const c_void) -> Result<(), FmuError> {
        if state.is_null() {
            return Ok(());
        }
        let i = self.index_of(state)?;
        self.states.remove(i);
        Ok(())
    }

    /// fmi2SerializeFMUstate (and, by its length, fmi2SerializedFMUstateSize).
    pub fn serialize_fmu_state(&self, state: *const c_void) -> Result<Vec<u8>, FmuError> {
        let i = self.index_of(state)?;
        self.states[i].to_bytes()
    }

    /// fmi2DeSerializeFMUstate: a new state handed out.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<*mut c_void, FmuError> {
        let s = SavedState::from_bytes(bytes, description::guid())?;
        s.check()?;
        Ok(self.hand_out(s))
    }
}

/// Whether two parameter sets are the same bit for bit (a NaN set before initialization
/// equals itself here, unlike under `==`).
fn same_settings(a: &Settings, b: &Settings) -> bool {
    a == b || matches!((postcard::to_stdvec(a), postcard::to_stdvec(b)), (Ok(x), Ok(y)) if x == y)
}

/// The signals' references in the order of the XML and of [`Signal`].
const ALL_SIGNALS: [u32; Signal::COUNT] = {
    let mut all = [0; Signal::COUNT];
    let mut k = 0;
    while k < Signal::COUNT {
        all[k] = FIRST_SIGNAL + k as u32;
        k += 1;
    }
    all
};

/// The place of `vrs[0]` among the signals when `vrs` are consecutive signals (`vrs[k]` the
/// signal after `vrs[k − 1]`), one or more: their values are one slice of the signals. The
/// test has no early exit, so that it runs four references at a time.
#[inline]
fn consecutive_signals(vrs: &[u32]) -> Option<usize> {
    let first = *vrs.first()?;
    let start = first.wrapping_sub(FIRST_SIGNAL) as usize;
    if start >= Signal::COUNT || vrs.len() > Signal::COUNT - start {
        return None;
    }
    let off = vrs.iter().zip(first..).fold(0, |off, (vr, expected)| off | (vr ^ expected));
    (off == 0).then_some(start)
}
