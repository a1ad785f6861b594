//! One simulation run of the FMU: the command designed at initialization,
//! the plant, the integrator state and the quantities derived once
//! (coupled natural frequencies). All physics is the core's; this file only
//! puts the pieces together from the [`Settings`].
//!
//! Flow: [`Run::prepare`] resolves the settings and hands them to the core's runner
//! (`sim::Rig`): it validates the parameters, builds the plant and its frequencies, designs
//! the command as the one-leg maneuver `move_to(d)` (or the maneuver script's legs) and sets
//! up the `sim::Simulation` from the initial state; for `command = external` it sets up the
//! simulation of the held input `u_acc_ext`; for the live commands `target` and `joystick`
//! the same held input, stepped by `super::live` through the re-planned or shaped pieces.
//! [`Run::advance_to`] is what fmi2DoStep calls: `Simulation::advance_to`, which stops at
//! every switch time and allocates nothing.

use super::error::FmuError;
use super::live::{Joystick, Live, LiveState, Target};
use super::resources;
use super::settings::{Inputs, Settings};
use crate::command::Leg;
use crate::command::Plan;
use crate::command::{ReplanSpec, RobustReplan};
use crate::model::Params;
use crate::registry::InputDrive;
use crate::sim::{Maneuver, Rig, Simulation, Snapshot, Tolerances};
use std::cell::OnceCell;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The continuous outputs that are not states, in the order of [`Run::signals`] (each row of
/// the signals in the variable table names its place here as its element).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    X,
    V,
    UAcc,
    Theta,
    ThetaDot,
    Delta,
    FWall,
    VibAmp,
    Psi,
}

impl Signal {
    /// Number of signals.
    pub const COUNT: usize = Signal::Psi as usize + 1;
}

/// The designed command, the simulation and the derived constants.
#[derive(Clone, Debug)]
pub struct Run {
    /// The parameters this run was built from.
    pub settings: Settings,
    /// The designed command (None for `command = external`).
    pub plan: Option<Plan>,
    /// The robust command's (or `auto`'s choice's) worst case over the sampled plants [% of
    /// TORB's] (0 otherwise).
    pub robust_worst: f64,
    /// The item value of the command that drives the jib (`command_used`).
    pub command_used: i32,
    /// The plant driven by the command, and the integrator.
    pub sim: Simulation,
    /// Coupled natural frequencies of the plant `ω_{n,1..n+1}` \[rad/s\].
    pub omega_n: Vec<f64>,
    /// For a maneuver script with level changes: from each change time, the frequencies of the
    /// plant in force (for `vib_amp`).
    later_omega_n: Vec<(f64, Vec<f64>)>,
    /// The live command (`command = target`, `joystick`), None otherwise.
    pub live: Option<Live>,
    /// Why the last re-plan failed, until the instance has logged it.
    pub warning: Option<String>,
    /// The experiment's start time \[s\] (the run's clock counts from it).
    pub t_start: f64,
    /// `1/ω` of `omega_n` and of each of `later_omega_n`, for `vib_amp` at every step.
    inv_omega_n: Vec<Vec<f64>>,
    /// The signals of the run as it stands, formed in one pass on the first read after a
    /// change ([`Run::changed`] empties it).
    signals: OnceCell<[f64; Signal::COUNT]>,
}

/// Fails when a frequency of `omega_n` (a calculated parameter) or its reciprocal, which
/// `vib_amp` reads, is not finite; `inv` holds the reciprocals of every set.
fn finite_frequencies(inv: &[Vec<f64>]) -> Result<(), FmuError> {
    match inv.iter().flatten().find(|w| !(w.is_finite() && (1.0 / **w).is_finite())) {
        Some(w) => Err(FmuError::OutputNotFinite {
            name: "a coupled natural frequency omega_n".into(),
            value: 1.0 / w,
            t: 0.0,
            when: "the frequencies of the plant, and vib_amp reads 1/omega_n",
        }),
        None => Ok(()),
    }
}

/// The reciprocals of `omega_n` and of each later set of frequencies.
fn reciprocals(omega_n: &[f64], later: &[(f64, Vec<f64>)]) -> Vec<Vec<f64>> {
    let inv = |w: &[f64]| w.iter().map(|w| 1.0 / w).collect();
    std::iter::once(inv(omega_n)).chain(later.iter().map(|(_, w)| inv(w))).collect()
}

impl Run {
    /// Validates `settings`, designs the command (or the maneuver script's legs) and starts
    /// the simulation at t = 0. `resources` is the resource location the importer gave; what
    /// a maneuver script prints goes to `script_log` (the importer's logger).
    pub fn prepare(
        settings: &Settings,
        inputs: &Inputs,
        resources: &str,
        script_log: &dyn Fn(&str),
    ) -> Result<Run, FmuError> {
        let r = settings.resolve()?;
        let maneuver = settings.maneuver()?;
        let rig = Rig::new(&r.params, r.model, r.tolerances)?;
        // one decomposition for the frequencies and the exact stepper
        let modal = rig.modal()?;
        let omega_n = modal.natural_frequencies();
        if let Some(input_command) = r.input.value() {
            if !maneuver.is_empty() {
                return Err(FmuError::setting(
                    "maneuver",
                    maneuver,
                    "empty when command = external, target or joystick (a script's legs and an input \
                     cannot both drive the jib)",
                ));
            }
            let mut sim = rig.hold(inputs.u_acc_ext, &r.x0)?;
            sim.step_linear_exactly_with(&rig.plant, &modal);
            let (live, warning) = match r.input {
                InputDrive::Target => {
                    let s = &r.spec;
                    let robust = (s.robust_h != 0.0 || s.robust_a != 0.0).then_some(RobustReplan {
                        eps_h: s.robust_h,
                        eps_a: s.robust_a,
                        samples: s.robust_samples,
                        tol: s.robust_tol,
                    });
                    let spec = ReplanSpec {
                        grid: s.dtau_grid,
                        robust,
                        correction: r.replan_interval,
                        spill_max: s.spill_max,
                    };
                    let mut target = Target::new(&r.params, spec)?;
                    let warning = target.first_plan(&sim, inputs.x_target)?;
                    (Some(Live::Target(target)), warning)
                }
                InputDrive::Joystick => {
                    let j = Joystick::new(
                        &r.params,
                        r.live_shaper,
                        r.spec.v_tol,
                        r.spec.dtau_grid,
                        inputs.v_demand,
                    )?;
                    (Some(Live::Joystick(j)), None)
                }
                _ => (None, None),
            };
            if let Some(live) = &live {
                sim.set_hold(live.accel(0.0));
            }
            let inv_omega_n = reciprocals(&omega_n, &[]);
            finite_frequencies(&inv_omega_n)?;
            let run = Run {
                settings: settings.clone(),
                plan: None,
                robust_worst: 0.0,
                command_used: input_command,
                sim,
                inv_omega_n,
                omega_n,
                later_omega_n: Vec::new(),
                live,
                warning,
                t_start: 0.0,
                signals: OnceCell::new(),
            };
            run.check_outputs(inputs, "the initial state")?;
            return Ok(run);
        }
        let Maneuver { schedule, mut sim } = if maneuver.is_empty() {
            rig.single_move(&r.spec, &r.x0)?
        } else {
            let path = script_path(maneuver, resources)?;
            let legs = eval_script(&path, &r.params, script_log)?;
            rig.maneuver(&legs, 0.0, &r.x0)?
        };
        let later_omega_n = rig.later_frequencies(&schedule)?;
        // dtau_used, steps, A[k] and robust_worst describe the first move; T and t_a the whole
        // maneuver
        let Some((mut plan, detail, leg_command)) = schedule.legs.iter().find_map(|l| {
            let Leg::MoveTo { spec, .. } = &l.leg else { return None };
            Some((l.plan.clone()?, l.detail.clone()?, spec.command))
        }) else {
            return Err(FmuError::setting(
                "maneuver",
                maneuver,
                "a script whose maneuver has at least one move_to leg of nonzero length",
            ));
        };
        let robust_worst = detail.worst_percent().unwrap_or(0.0);
        let command_used = detail.command_used(leg_command).entry().value;
        plan.command = schedule.command;
        sim.step_linear_exactly_with(&rig.plant, &modal);
        let inv_omega_n = reciprocals(&omega_n, &later_omega_n);
        finite_frequencies(&inv_omega_n)?;
        let run = Run {
            settings: settings.clone(),
            plan: Some(plan),
            robust_worst,
            command_used,
            sim,
            omega_n,
            later_omega_n,
            live: None,
            warning: None,
            t_start: 0.0,
            inv_omega_n,
            signals: OnceCell::new(),
        };
        run.check_outputs(inputs, "the initial state")?;
        Ok(run)
    }

    /// Whether the jib follows the input `u_acc_ext`.
    pub fn external(&self) -> bool {
        self.plan.is_none() && self.live.is_none()
    }

    /// Whether a communication point has work for [`Run::settle`] or a warning to log: a
    /// target command, or a re-plan that failed.
    #[inline]
    pub fn settles(&self) -> bool {
        matches!(self.live, Some(Live::Target(_))) || self.warning.is_some()
    }

    /// `command = target` at a communication point: re-plans when `x_target` differs from the
    /// last target tried, else corrects the moving plan when a correction is due
    /// (`replan_interval`); a failure is kept in [`Run::warning`]. Allocates nothing otherwise;
    /// any other command has nothing to do. Out of line (its caller too, see
    /// `Instance::settle`): inlined into its caller it measured 4 % slower on the linear
    /// maneuver through the unit, with the same instructions.
    #[inline(never)]
    pub fn settle(&mut self, inputs: &Inputs) {
        if let Some(Live::Target(target)) = &mut self.live {
            let t = self.sim.time();
            let before = target.plan_accel(t);
            let replans = target.replans;
            let mut warning = target.retarget(&self.sim, inputs.x_target, false);
            if warning.is_none() && target.replans == replans {
                // no new target: a correction of the moving plan, when one is due
                warning = target.correct(&self.sim);
            }
            if let Some(w) = warning {
                self.warning = Some(w);
            }
            let a = target.plan_accel(t);
            // a re-plan or a correction may change the piece in force, the one signal of the
            // live plan (u_acc): the jib's position and velocity and the plant's state stay
            if a.to_bits() != before.to_bits() {
                self.signals.take();
            }
            self.sim.set_hold(a);
        }
    }

    /// The live command's state, for an FMU state.
    pub fn live_state(&self) -> Option<LiveState> {
        self.live.as_ref().map(Live::state)
    }

    /// Whether the jib moves now: a live command before its arrival or while its shaper
    /// moves, a designed command before its end, an external input while it or v is nonzero.
    pub fn moving(&self, inputs: &Inputs) -> bool {
        let t = self.sim.time();
        match &self.live {
            Some(live) => live.moving(t),
            None if self.external() => inputs.u_acc_ext != 0.0 || self.sim.jib().1 != 0.0,
            None => t < self.duration() - super::live::slack(t),
        }
    }

    /// `command = target`: the target of the plan in force \[m\]; 0 for the other commands.
    pub fn x_target_used(&self) -> f64 {
        match &self.live {
            Some(Live::Target(t)) => t.plan.x_target,
            _ => 0.0,
        }
    }

    /// `command = target`: the planned arrival at rest of the plan in force \[s\]; a designed
    /// command's end; 0 for external and joystick.
    pub fn arrival(&self) -> f64 {
        match &self.live {
            Some(Live::Target(t)) => self.t_start + t.plan.arrival(),
            Some(Live::Joystick(_)) => 0.0,
            None if self.external() => 0.0,
            None => self.t_start + self.duration(),
        }
    }

    /// `command = target`: successful re-plans so far (the one at initialization included).
    pub fn replans(&self) -> i32 {
        match &self.live {
            Some(Live::Target(t)) => i32::try_from(t.replans).unwrap_or(i32::MAX),
            _ => 0,
        }
    }

    /// Integrates to simulation time `t` (seconds since the start time), with the
    /// held input `u_acc_ext` for an external command (landing on `t`: the input may change
    /// there); a designed command takes the integrator's natural steps and reads the state
    /// at `t` from the dense output. Allocates nothing.
    pub fn advance_to(&mut self, t: f64, inputs: &Inputs) -> Result<(), FmuError> {
        let t = t.max(self.sim.time());
        if let Some(live) = &mut self.live {
            live.advance(&mut self.sim, t, inputs.v_demand)?;
        } else if self.external() {
            self.sim.set_hold(inputs.u_acc_ext);
            self.sim.advance_to(t)?;
        } else {
            self.sim.advance_dense(t)?;
        }
        Ok(())
    }

    /// Changes the integrator's relative tolerance from now on (`rtol` is tunable).
    pub fn set_rtol(&mut self, rtol: f64) -> Result<(), FmuError> {
        self.sim.set_tolerances(Tolerances { rtol, ..Tolerances::default() })?;
        self.settings.set(super::settings::position("rtol"), crate::registry::Value::Real(rtol));
        Ok(())
    }

    /// Restores the integration state saved by [`Simulation::snapshot`] and the live
    /// command's (which a run has exactly when it has a live command); on an error the run
    /// is unchanged.
    pub fn restore(&mut self, s: &Snapshot, live: Option<&LiveState>) -> Result<(), FmuError> {
        let restored = match (&self.live, live) {
            (Some(current), Some(state)) => {
                let mut l = current.clone();
                l.restore(state, s.t).map_err(FmuError::Serialization)?;
                Some(l)
            }
            (None, None) => None,
            _ => {
                return Err(FmuError::Serialization(
                    "the state's live command (target or joystick) does not match the parameters' command"
                        .into(),
                ));
            }
        };
        self.sim.restore(s).map_err(FmuError::Serialization)?;
        self.live = restored;
        self.warning = None;
        Ok(())
    }

    /// Command duration `T` \[s\] (0 for an external command).
    pub fn duration(&self) -> f64 {
        self.plan.as_ref().map_or(0.0, |p| p.command.duration())
    }

    /// End of the acceleration stage `t_a` \[s\] (0 for an external command).
    pub fn accel_end(&self) -> f64 {
        self.plan.as_ref().map_or(0.0, |p| p.command.accel_end())
    }

    /// Step length of the acceleration stage \[s\] (0 for an external command).
    pub fn dtau(&self) -> f64 {
        self.plan.as_ref().map_or(0.0, |p| p.dtau)
    }

    /// Acceleration-stage amplitudes `A_1..A_m` \[m/s²\].
    pub fn amplitudes(&self) -> &[f64] {
        self.plan.as_ref().map_or(&[], |p| &p.amplitudes)
    }

    /// Jib acceleration `(ü, u̇, u)` now; an external command reports the input as it is now.
    pub fn jib(&self, inputs: &Inputs) -> (f64, f64, f64) {
        let (a, v, x) = self.sim.jib();
        match &self.live {
            // the piece in force over the coming step (its right limit at a switch)
            Some(live) => (live.accel(self.sim.time()), v, x),
            None if self.external() => (inputs.u_acc_ext, v, x),
            None => (a, v, x),
        }
    }

    /// The reciprocals `1/ω_{n,k}` of the plant in force for `vib_amp` (the level, and with
    /// it the frequencies, may change between a script's legs).
    fn inv_omega_now(&self) -> &[f64] {
        let t = self.sim.time();
        // the set in force: 0 for omega_n, k + 1 for the k-th later one
        let set = self.later_omega_n.iter().rposition(|(from, _)| *from <= t).map_or(0, |k| k + 1);
        &self.inv_omega_n[set]
    }

    /// The signals now (see [`Signal`]); formed once after each change, so that reading them
    /// one by one costs a look-up each. The instance calls [`Run::changed`] before every call
    /// but a read of values.
    pub fn signals(&self, inputs: &Inputs) -> &[f64; Signal::COUNT] {
        self.signals.get_or_init(|| {
            let (u_acc, v, x) = self.jib(inputs);
            let (plant, state) = (self.sim.plant(), self.sim.state());
            // δ, F_wall and vib_amp (eq. 15) in one pass over the modes
            let sums = plant.mode_sums(state, self.inv_omega_now(), 1.0 / plant.model.level);
            let mut s = [0.0; Signal::COUNT];
            s[Signal::X as usize] = x;
            s[Signal::V as usize] = v;
            s[Signal::UAcc as usize] = u_acc;
            s[Signal::Theta as usize] = self.theta();
            s[Signal::ThetaDot as usize] = self.theta_dot();
            s[Signal::Delta as usize] = sums.wave_height;
            s[Signal::FWall as usize] = sums.wall_force;
            s[Signal::VibAmp as usize] = sums.vibration_amplitude;
            s[Signal::Psi as usize] = self.sim.psi();
            s
        })
    }

    /// Fails when an output now would not be finite (`when` says after what): the signals,
    /// formed here once (a read that follows copies them), and the state the other outputs
    /// read. The common case is one pass of comparisons over values formed anyway.
    pub fn check_outputs(&self, inputs: &Inputs, when: &'static str) -> Result<(), FmuError> {
        let finite =
            self.signals(inputs).iter().chain(self.sim.state()).fold(true, |ok, v| ok & v.is_finite());
        if finite { Ok(()) } else { Err(self.not_finite(inputs, when)) }
    }

    /// The first output of [`Run::check_outputs`] that is not finite, named.
    #[cold]
    #[inline(never)]
    fn not_finite(&self, inputs: &Inputs, when: &'static str) -> FmuError {
        let t = self.sim.time();
        let named = |vr: u32, value: f64| {
            let name = super::variables::by_reference(vr).map_or("an output", |v| v.name);
            FmuError::OutputNotFinite { name: name.to_string(), value, t, when }
        };
        if let Some((k, v)) = self.signals(inputs).iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return named(super::variables::FIRST_SIGNAL + k as u32, *v);
        }
        let (index, value) = self
            .sim
            .state()
            .iter()
            .copied()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
            .unwrap_or((0, f64::NAN));
        FmuError::OutputNotFinite { name: format!("state value {index}"), value, t, when }
    }

    /// The run or the inputs may change: the signals are formed again on the next read.
    pub fn changed(&mut self) {
        self.signals.take();
    }

    /// Plant state component: `theta`, `q_k`, `theta_dot`, `q_dot_k` (0 beyond n).
    pub fn q(&self, k: usize) -> f64 {
        let n = self.sim.plant().n();
        if k < n { self.sim.state()[1 + k] } else { 0.0 }
    }

    /// Slosh rate of mode `k + 1` (0 beyond n).
    pub fn q_dot(&self, k: usize) -> f64 {
        let n = self.sim.plant().n();
        if k < n { self.sim.state()[n + 2 + k] } else { 0.0 }
    }

    /// Swing angle θ \[rad\].
    fn theta(&self) -> f64 {
        self.sim.state()[0]
    }

    /// Swing rate θ̇ \[rad/s\].
    fn theta_dot(&self) -> f64 {
        self.sim.state()[self.sim.plant().n() + 1]
    }
}

/// The legs of the maneuver script at `path`. What it prints is collected during the
/// evaluation and then handed to `log`, also when the script fails (its prints may say why):
/// the importer's process is not ours, nothing goes to its standard output or error.
fn eval_script(path: &Path, p: &Params, log: &dyn Fn(&str)) -> Result<Vec<Leg>, FmuError> {
    let printed: Arc<Mutex<Vec<String>>> = Arc::default();
    let sink = Arc::clone(&printed);
    let on_print = Arc::new(move |s: &str| {
        if let Ok(mut lines) = sink.lock() {
            lines.push(s.to_string());
        }
    });
    let legs = crate::script::eval_maneuver(path, p, on_print);
    let lines = printed.lock().map(|mut l| std::mem::take(&mut *l)).unwrap_or_default();
    for line in &lines {
        log(line);
    }
    legs.map_err(|e| FmuError::Script(e.to_string()))
}

/// The file a `maneuver` names: an absolute path as it is, otherwise a file in the
/// resources folder of the resource location the importer gave (a `file:` URI; FMI 3.0's
/// native path became one at instantiation), in this platform's path convention.
fn script_path(name: &str, location: &str) -> Result<PathBuf, FmuError> {
    let p = PathBuf::from(name);
    if p.is_absolute() {
        return Ok(p);
    }
    let dir = resources::folder(location, resources::Host::NATIVE).map_err(|why| {
        FmuError::Script(format!(
            "{name:?} is a relative name, read from the unit's resources folder, but {why}; \
             or name the script by an absolute path"
        ))
    })?;
    Ok(PathBuf::from(dir).join(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_paths_come_from_the_resource_location() {
        assert_eq!(
            script_path("pick_place.rhai", "file:///tmp/x/resources").unwrap(),
            PathBuf::from("/tmp/x/resources/pick_place.rhai")
        );
        assert_eq!(
            script_path("a.rhai", "file:///tmp/my%20dir/resources").unwrap(),
            PathBuf::from("/tmp/my dir/resources/a.rhai")
        );
        assert_eq!(script_path("a.rhai", "file:/tmp/r").unwrap(), PathBuf::from("/tmp/r/a.rhai"));
        assert_eq!(script_path("/abs/m.rhai", "file:///tmp/r").unwrap(), PathBuf::from("/abs/m.rhai"));
        // an absolute maneuver needs no resource location; a relative one names what is wrong
        assert_eq!(script_path("/abs/m.rhai", "").unwrap(), PathBuf::from("/abs/m.rhai"));
        let e = script_path("a.rhai", "http://host/r").unwrap_err().to_string();
        assert!(
            e.contains("\"a.rhai\"") && e.contains("\"http://host/r\"") && e.contains("absolute path"),
            "{e}"
        );
    }

    /// A maneuver script in a fresh per-process file.
    fn script(name: &str, body: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("crane-run-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, body).unwrap();
        path
    }

    #[test]
    fn what_a_script_prints_goes_to_the_log_also_when_it_fails() {
        let logged = std::cell::RefCell::new(Vec::<String>::new());
        let log = |m: &str| logged.borrow_mut().push(m.to_string());
        let ok = script("prints.rhai", "print(\"leg one\"); debug(2 + 3); move_to(0.6, msic())");
        let legs = eval_script(&ok, &Params::default(), &log).unwrap();
        assert_eq!(legs.len(), 1);
        assert_eq!(logged.borrow().len(), 2);
        assert_eq!(logged.borrow()[0], "leg one");
        assert!(logged.borrow()[1].contains('5'), "{:?}", logged.borrow());
        logged.borrow_mut().clear();
        let bad = script("fails.rhai", "print(\"before\"); move_to(\"far\", msic())");
        assert!(matches!(eval_script(&bad, &Params::default(), &log), Err(FmuError::Script(_))));
        assert_eq!(*logged.borrow(), vec!["before".to_string()]);
    }

    #[test]
    fn the_unit_engine_has_no_study_plot_or_table_bindings() {
        for call in [
            "simulate(crane(), msic())",
            "print_table([#{ a: 1 }])",
            "sensitivity(crane(), [])",
            "plot(0, \"x.png\")",
        ] {
            let path = script("study.rhai", &format!("{call}; move_to(0.6, msic())"));
            let err = eval_script(&path, &Params::default(), &|_| {}).unwrap_err().to_string();
            assert!(err.contains("Function not found"), "{call}: {err}");
        }
    }
}
