//! `simulate(crane, maneuver, #{ t_end: …, dt_out: … })` and what it returns:
//! a response whose columns scripts index (`r["theta"]`), with the metrics
//! `psi`, `T`, `residual`, `residual_torb`, `residual_percent`, `max_delta`,
//! `max_theta` and one map per leg (`r.legs`).

use super::command::{ScriptCommand, ScriptLive};
use super::crane::Crane;
use super::maneuver::ScriptManeuver;
use super::values::{RResult, fail, number, opt_string, record};
use crate::command::{Leg, LiveShaper, torb};
use crate::model::{ModelKind, Params};
use crate::sim::{LegOutcome, Response, Rig, Sampled, Sampling, Tolerances, percent_of};
use rhai::{Array, CustomType, Dynamic, Map, TypeBuilder};
use std::sync::Arc;

/// How a run is made (the options map of `simulate`).
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// End of the run \[s\] (default: end of the maneuver + 2 s).
    pub t_end: Option<f64>,
    /// Output step \[s\].
    pub dt_out: f64,
    pub model: ModelKind,
    pub tolerances: Tolerances,
    /// Initial swing angle \[rad\], rate [rad/s] and first slosh displacement \[m\].
    pub theta_0: f64,
    pub theta_dot_0: f64,
    pub q1_0: f64,
    /// Jib start position \[m\].
    pub start: f64,
    /// Legend label.
    pub label: Option<String>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            t_end: None,
            dt_out: 1e-3,
            model: ModelKind::Nonlinear,
            tolerances: Tolerances::default(),
            theta_0: 0.0,
            theta_dot_0: 0.0,
            q1_0: 0.0,
            start: 0.0,
            label: None,
        }
    }
}

impl RunOptions {
    /// Reads the options map; an unknown key is an error listing the known ones.
    pub fn from_map(map: &Map) -> RResult<RunOptions> {
        const KNOWN: &[&str] =
            &["t_end", "dt_out", "model", "rtol", "theta_0", "theta_dot_0", "q1_0", "start", "label"];
        let mut o = RunOptions::default();
        for (k, v) in map {
            let k = k.as_str();
            match k {
                "t_end" => o.t_end = Some(number(v, k)?),
                "dt_out" => o.dt_out = number(v, k)?,
                "rtol" => o.tolerances.rtol = number(v, k)?,
                "theta_0" => o.theta_0 = number(v, k)?,
                "theta_dot_0" => o.theta_dot_0 = number(v, k)?,
                "q1_0" => o.q1_0 = number(v, k)?,
                "start" => o.start = number(v, k)?,
                "model" => {
                    o.model = match opt_string(map, k)?.as_deref() {
                        Some("nonlinear") => ModelKind::Nonlinear,
                        Some("linear") => ModelKind::Linear,
                        other => {
                            return fail(format!(
                                "model = {other:?} is not allowed: use \"nonlinear\" or \"linear\""
                            ));
                        }
                    }
                }
                "label" => o.label = opt_string(map, k)?,
                _ => {
                    return fail(format!(
                        "unknown simulate option {k:?}; the options are {}",
                        KNOWN.join(", ")
                    ));
                }
            }
        }
        if !(o.dt_out.is_finite() && o.dt_out > 0.0) {
            return fail(format!(
                "dt_out = {} is not allowed: it must be a finite output step > 0 s",
                o.dt_out
            ));
        }
        for (name, v) in [("theta_0", o.theta_0), ("theta_dot_0", o.theta_dot_0), ("q1_0", o.q1_0)] {
            if !v.is_finite() {
                return fail(format!("{name} = {v} is not allowed: the initial state is a finite number"));
            }
        }
        Ok(o)
    }

    /// The initial state `[θ, q_1..q_n, θ̇, q̇_1..q̇_n]` of an `n`-mode plant these options give.
    pub fn initial_state(&self, n: usize) -> Vec<f64> {
        crate::model::initial_state(n, self.theta_0, self.theta_dot_0, self.q1_0)
    }
}

/// A simulated maneuver: the sampled response and its metrics.
#[derive(Clone, Debug)]
pub struct ScriptResponse {
    pub response: Arc<Response>,
    pub label: String,
    /// Duration of the maneuver \[s\] and end of the first acceleration stage \[s\].
    pub duration: f64,
    pub t_a: f64,
    pub legs: Vec<LegOutcome>,
    /// What a run kept going through (a live run's re-plans that failed, with why).
    pub warnings: Vec<String>,
    /// The plant, legs and options it was run with (`None` for a live run), for the TORB
    /// reference of a plot.
    pub source: Option<Arc<RunSource>>,
}

/// What a planned run was made of.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSource {
    pub params: Params,
    pub legs: Vec<Leg>,
    pub opts: RunOptions,
}

/// Runs `legs` on the plant `p` as `opts` says.
pub fn run(p: &Params, legs: &[Leg], opts: &RunOptions) -> RResult<ScriptResponse> {
    run_native(p, legs, opts).or_else(fail)
}

/// [`run`] with a plain error string (for parallel sweeps, outside the engine): the core's
/// runner samples the maneuver, this adds the legend label.
pub fn run_native(p: &Params, legs: &[Leg], opts: &RunOptions) -> Result<ScriptResponse, String> {
    let x0 = opts.initial_state(p.n_modes);
    let sampling = Sampling { t_end: opts.t_end, dt_out: opts.dt_out };
    let Sampled { response, duration, t_a, legs: outcomes } = Rig::new(p, opts.model, opts.tolerances)
        .and_then(|rig| rig.sampled(legs, opts.start, &x0, sampling))
        .map_err(|e| e.to_string())?;
    Ok(ScriptResponse {
        response: Arc::new(response),
        label: opts.label.clone().unwrap_or_default(),
        duration,
        t_a,
        legs: outcomes,
        warnings: Vec::new(),
        source: Some(Arc::new(RunSource { params: p.clone(), legs: legs.to_vec(), opts: opts.clone() })),
    })
}

impl ScriptResponse {
    /// Ψ \[mm\] over the first acceleration stage.
    pub fn psi(&self) -> f64 {
        let r = &self.response;
        let k = r.t.partition_point(|&t| t <= self.t_a).max(1) - 1;
        r.psi().get(k).copied().unwrap_or(0.0)
    }

    /// The last move's residual and TORB's there.
    pub fn last_residual(&self) -> Option<(f64, f64)> {
        self.legs.iter().rev().find_map(|l| l.residual)
    }

    /// The same legs made by TORB on the same plant from the same state, sampled over this
    /// run's time span (`None` for a live run, or a run whose moves are TORB's already).
    pub fn torb_reference(&self) -> Option<Result<ScriptResponse, String>> {
        let src = self.source.as_ref()?;
        let torb = crate::sim::torb_legs(&src.legs);
        if torb == src.legs {
            return None;
        }
        let t_end = self.response.t.last().copied();
        let opts = RunOptions { t_end, label: None, ..src.opts.clone() };
        Some(run_native(&src.params, &torb, &opts))
    }

    /// The targets of its moves \[m\], each once, in order.
    pub fn targets(&self) -> Vec<f64> {
        let mut out: Vec<f64> = Vec::new();
        for l in self.legs.iter().filter(|l| l.kind == "move_to") {
            if !out.contains(&l.to) {
                out.push(l.to);
            }
        }
        out
    }

    /// The last move's residual in percent of TORB's ([`crate::sim::RESIDUAL_DEFINITION`]).
    pub fn residual_percent(&self) -> Option<f64> {
        self.last_residual().map(|(s, t)| percent_of(s, t))
    }

    fn legs_array(&self) -> Array {
        self.legs
            .iter()
            .map(|l| {
                let mut m = record([
                    ("kind", l.kind.into()),
                    ("start", l.start.into()),
                    ("end", l.end.into()),
                    ("from", l.from.into()),
                    ("to", l.to.into()),
                    ("level", l.level.into()),
                    ("dtau", l.dtau.into()),
                    ("steps", (l.steps as rhai::INT).into()),
                ]);
                if let Some((s, t)) = l.residual {
                    m.extend(record([
                        ("residual", s.into()),
                        ("residual_torb", t.into()),
                        ("residual_percent", percent_of(s, t).into()),
                    ]));
                }
                Dynamic::from_map(m)
            })
            .collect()
    }
}

fn as_legs(what: &Dynamic, crane: &Crane) -> RResult<Vec<Leg>> {
    if let Some(m) = what.clone().try_cast::<ScriptManeuver>() {
        Ok(m.legs())
    } else if let Some(c) = what.clone().try_cast::<ScriptCommand>() {
        // A command alone is one move over the crane's distance d.
        Ok(vec![Leg::MoveTo { to: crane.0.distance, spec: c.0 }])
    } else {
        fail(format!("simulate needs a maneuver or a command, got {}", what.type_name()))
    }
}

/// `simulate(crane, maneuver_or_command[, options])`; a live command (`target(…)`,
/// `joystick(…)`) takes its schedule from the options (`x_target`, `v_demand`).
pub fn simulate(crane: &Crane, what: &Dynamic, opts: &Map) -> RResult<ScriptResponse> {
    if let Some(live) = what.clone().try_cast::<ScriptLive>() {
        return simulate_live(crane, &live, opts);
    }
    for key in LIVE_KEYS {
        if opts.contains_key(key) {
            return fail(format!(
                "the option {key} is for live commands: simulate(c, target(#{{..}}), #{{ x_target: [[0, 0.6], [1, 0.3]] }}) \
                 or simulate(c, joystick(#{{..}}), #{{ v_demand: [[0, 0.3], [2, 0]] }}), not for a {}",
                what.type_name()
            ));
        }
    }
    let legs = as_legs(what, crane)?;
    run(&crane.0, &legs, &RunOptions::from_map(opts)?)
}

/// The schedule options of live commands.
const LIVE_KEYS: [&str; 2] = ["x_target", "v_demand"];

/// A schedule `[[t, value], ..]` of option `key`.
fn schedule(value: &Dynamic, key: &str) -> RResult<Vec<(f64, f64)>> {
    let example = if key == "x_target" { "[[0, 0.6], [1.0, 0.3]]" } else { "[[0, 0.3], [2, 0]]" };
    let pairs = value.clone().into_array().or_else(|t| {
        fail(format!("{key} must be an array of [t, {key}] pairs such as {example}, not a {t}"))
    })?;
    pairs
        .iter()
        .enumerate()
        .map(|(i, pair)| {
            let entries = pair.clone().into_array().unwrap_or_default();
            if entries.len() != 2 {
                return fail(format!(
                    "{key} entry {i} ({pair}) is not allowed: each entry is a pair [t, {key}] such as {example}"
                ));
            }
            Ok((number(&entries[0], &format!("{key} entry {i}: t"))?, number(&entries[1], &format!("{key} entry {i}: {key}"))?))
        })
        .collect()
}

/// A live run: `target(…)` over the `x_target` schedule or `joystick(…)` over `v_demand`,
/// from rest at x = 0. Without `t_end` a target run ends 10 s after its last target's
/// time, a joystick run its ramp, shaper and 2 s after the last demand. Each successful
/// re-plan is a leg `retarget`, a joystick session one leg `joystick`; the last leg has the
/// mean residual from its arrival to the end and TORB's, over the same displacement and
/// time after its move.
fn simulate_live(crane: &Crane, live: &ScriptLive, opts: &Map) -> RResult<ScriptResponse> {
    let (key, other) = match live {
        ScriptLive::Target(_) => ("x_target", "v_demand"),
        ScriptLive::Joystick { .. } => ("v_demand", "x_target"),
    };
    if opts.contains_key(other) {
        return fail(format!("{} follows the option {key}, not {other}", live.describe()));
    }
    let Some(sched) = opts.get(key) else {
        return fail(format!(
            "{} needs the option {key}: an array of [t, {key}] pairs, the first at t = 0",
            live.describe()
        ));
    };
    let sched = schedule(sched, key)?;
    let rest: Map =
        opts.iter().filter(|(k, _)| k.as_str() != key).map(|(k, v)| (k.clone(), v.clone())).collect();
    let o = RunOptions::from_map(&rest)?;
    if o.start != 0.0 || o.theta_0 != 0.0 || o.theta_dot_0 != 0.0 || o.q1_0 != 0.0 {
        return fail("a live run starts at rest at x = 0: start, theta_0, theta_dot_0 and q1_0 must be 0");
    }
    let p = &crane.0;
    let rig = Rig::new(p, o.model, o.tolerances).or_else(|e| fail(e.to_string()))?;
    let last = sched.last().map_or(0.0, |s| s.0);
    let (run, kind) = match live {
        ScriptLive::Target(spec) => {
            let t_end = o.t_end.unwrap_or(last + 10.0);
            (rig.track(spec, &sched, t_end, o.dt_out).or_else(|e| fail(e.to_string()))?, "retarget")
        }
        ScriptLive::Joystick { shaper, v_tol, dt } => {
            let s = LiveShaper::for_plant(p, *shaper, *v_tol, *dt).or_else(|e| fail(e.to_string()))?;
            let t_end = o.t_end.unwrap_or(last + p.v_max / p.a_max + s.shaper().duration() + 2.0);
            (rig.joystick(s, &sched, t_end, o.dt_out).or_else(|e| fail(e.to_string()))?, "joystick")
        }
    };
    let r = &run.response;
    let end = r.len() - 1;
    let t_end = r.t[end];
    // the residual after the last move, next to TORB's over the same displacement on the same
    // plant: means over the time from the arrival to the end (the nonlinear plant trades
    // energy between its modes at rest, so an instant's value beats)
    let arrival = match live {
        ScriptLive::Target(_) => run.arrivals.last().map_or(0.0, |a| a.arrival),
        // the shaped command's last acceleration
        ScriptLive::Joystick { .. } => {
            run.command.segments().iter().rev().find(|s| s.shape.accel(s.start) != 0.0).map_or(0.0, |s| s.end)
        }
    };
    let mean_after = |resp: &Response, from: f64| {
        let vib = resp.vib_amp();
        let k = resp.t.partition_point(|&t| t < from).min(vib.len() - 1);
        vib[k..].iter().sum::<f64>() / (vib.len() - k) as f64
    };
    let torb_residual = || -> RResult<f64> {
        let d = r.x[end].abs();
        if d == 0.0 {
            return Ok(0.0);
        }
        let c = torb(d, p.v_max, p.a_max).or_else(|e| fail(e.to_string()))?;
        let window = (t_end - arrival).max(0.0);
        let resp = rig
            .command(&c, &[])
            .and_then(|mut sim| Ok(sim.sample(c.duration() + window, o.dt_out)?))
            .or_else(|e| fail(e.to_string()))?;
        Ok(mean_after(&resp, c.duration()))
    };
    let residual = Some((mean_after(r, arrival), torb_residual()?));
    let at = |t: f64| r.x[r.t.partition_point(|&s| s < t).min(end)];
    let mut legs: Vec<LegOutcome> = match live {
        ScriptLive::Target(spec) => run
            .arrivals
            .iter()
            .map(|a| LegOutcome {
                kind,
                start: a.time,
                end: a.arrival,
                from: at(a.time),
                to: a.x_target,
                level: p.level,
                dtau: spec.grid,
                steps: ((a.arrival - a.time) / spec.grid).round() as usize,
                residual: None,
            })
            .collect(),
        ScriptLive::Joystick { .. } => vec![LegOutcome {
            kind,
            start: 0.0,
            end: t_end,
            from: 0.0,
            to: r.x[end],
            level: p.level,
            dtau: 0.0,
            steps: 0,
            residual: None,
        }],
    };
    if let Some(l) = legs.last_mut() {
        l.residual = residual;
    }
    let warnings = run
        .kept
        .iter()
        .map(|(t, why)| format!("the re-plan at t = {t} s kept the plan in force: {why}"))
        .collect();
    let duration = legs.last().map_or(0.0, |l| l.end);
    Ok(ScriptResponse {
        response: Arc::new(run.response),
        label: o.label.unwrap_or_default(),
        duration,
        t_a: t_end,
        legs,
        warnings,
        source: None,
    })
}

/// The cases of `simulate_all`: `[crane, maneuver]` pairs or maps `#{ crane, maneuver, label }`.
pub fn parse_cases(cases: &Array, opts: &Map) -> RResult<Vec<(Params, Vec<Leg>, RunOptions)>> {
    let base = RunOptions::from_map(opts)?;
    cases
        .iter()
        .enumerate()
        .map(|(i, case)| {
            let (crane, what, label) = if case.is_array() {
                let pair = case.clone().into_array().unwrap_or_default();
                if pair.len() != 2 {
                    return fail(format!(
                        "case {i}: a pair [crane, maneuver] has 2 entries, not {}",
                        pair.len()
                    ));
                }
                (pair[0].clone(), pair[1].clone(), None)
            } else if case.is_map() {
                let m = case.clone().cast::<Map>();
                let get =
                    |k: &str| m.get(k).cloned().ok_or_else(|| format!("case {i}: the map has no {k:?}"));
                (get("crane").or_else(fail)?, get("maneuver").or_else(fail)?, opt_string(&m, "label")?)
            } else {
                return fail(format!("case {i}: expected [crane, maneuver] or #{{crane, maneuver}}"));
            };
            let Some(crane) = crane.try_cast::<Crane>() else {
                return fail(format!("case {i}: the first entry is not a crane"));
            };
            let legs = as_legs(&what, &crane)?;
            let mut o = base.clone();
            o.label = label.or(o.label);
            Ok((crane.0, legs, o))
        })
        .collect()
}

impl CustomType for ScriptResponse {
    fn build(mut b: TypeBuilder<Self>) {
        b.with_name("Response")
            .with_indexer_get(|r: &mut ScriptResponse, name: &str| -> RResult<Array> {
                match r.response.column(name) {
                    Some(c) => Ok(c.into_iter().map(Dynamic::from_float).collect()),
                    None => fail(format!(
                        "the response has no column {name:?}; its columns are {}",
                        r.response.column_names().join(", ")
                    )),
                }
            })
            .with_get("columns", |r: &mut ScriptResponse| -> Array {
                r.response.column_names().into_iter().map(Dynamic::from).collect()
            })
            .with_get("len", |r: &mut ScriptResponse| r.response.len() as rhai::INT)
            .with_get("label", |r: &mut ScriptResponse| r.label.clone())
            .with_set("label", |r: &mut ScriptResponse, l: &str| r.label = l.to_string())
            .with_get("psi", |r: &mut ScriptResponse| r.psi())
            .with_get("T", |r: &mut ScriptResponse| r.duration)
            .with_get("t_a", |r: &mut ScriptResponse| r.t_a)
            .with_get("max_delta", |r: &mut ScriptResponse| r.response.max_delta())
            .with_get("max_theta", |r: &mut ScriptResponse| r.response.max_theta())
            .with_get("residual", |r: &mut ScriptResponse| {
                r.last_residual().map_or(Dynamic::UNIT, |x| x.0.into())
            })
            .with_get("residual_torb", |r: &mut ScriptResponse| {
                r.last_residual().map_or(Dynamic::UNIT, |x| x.1.into())
            })
            .with_get("residual_percent", |r: &mut ScriptResponse| {
                r.residual_percent().map_or(Dynamic::UNIT, Dynamic::from_float)
            })
            .with_get("legs", |r: &mut ScriptResponse| r.legs_array())
            .with_get("warnings", |r: &mut ScriptResponse| -> Array {
                r.warnings.iter().cloned().map(Dynamic::from).collect()
            })
            .with_fn("to_string", |r: &mut ScriptResponse| {
                format!(
                    "response({} samples, T = {:.3} s, Ψ = {:.3} mm)",
                    r.response.len(),
                    r.duration,
                    r.psi()
                )
            });
    }
}

#[cfg(test)]
mod tests {
    #[cfg_attr(not(feature = "cli"), allow(unused_imports))]
    use crate::script::testing::{eval, float};

    // simulate is a binding of the command line's build
    #[cfg(feature = "cli")]
    #[test]
    fn columns_are_indexed_by_name() {
        let n = float(
            "let r = simulate(crane(#{ n: 2 }), torb(), #{ t_end: 1, dt_out: 0.01 }); r[\"q[2]\"].len()",
        );
        assert_eq!(n, 101.0, "samples at 0, 0.01, …, 1 s");
        let x = float("let r = simulate(crane(), torb(), #{ t_end: 3 }); r[\"x\"][r.len - 1]");
        assert!((x - 0.6).abs() < 1e-12, "the jib ends at d");
        let err = eval("simulate(crane(), torb())[\"thata\"]").unwrap_err();
        assert!(err.contains("no column \"thata\"") && err.contains("theta"), "{err}");
    }

    // simulate is a binding of the command line's build
    #[cfg(feature = "cli")]
    #[test]
    fn metrics_match_the_spec() {
        let psi = float("simulate(crane(), msic(#{ dtau: 0.24, decel: \"mirrored\" })).psi");
        assert!((psi - 3.53).abs() <= 0.05 * 3.53, "MODEL.md §7 Table 2: Ψ = 3.53 mm, got {psi}");
        let t = float("simulate(crane(), torb()).T");
        assert!((t - 2.333).abs() < 1e-3);
        // negated deceleration on the nonlinear plant: about 0.1 % of TORB's residual (MODEL.md §4)
        let pct = float("simulate(crane(), msic()).residual_percent");
        assert!(pct < 1.0, "{pct} %");
        assert!((float("simulate(crane(), torb()).residual_percent") - 100.0).abs() < 1e-9);
    }

    // simulate is a binding of the command line's build
    #[cfg(feature = "cli")]
    #[test]
    fn a_move_back_ends_at_its_target() {
        let x = float(
            "let r = simulate(crane(), move_to(0.6, msic()) + dwell(1) + move_to(-0.2, msic()), #{ dt_out: 0.01 }); \
             r[\"x\"][r.len - 1]",
        );
        assert!((x + 0.2).abs() < 1e-12, "x = {x}");
    }

    // simulate is a binding of the command line's build
    #[cfg(feature = "cli")]
    #[test]
    fn unknown_option_lists_the_options() {
        let err = eval("simulate(crane(), torb(), #{ tend: 3 })").unwrap_err();
        assert!(err.contains("\"tend\"") && err.contains("t_end"), "{err}");
    }

    // simulate is a binding of the command line's build
    #[cfg(feature = "cli")]
    #[test]
    fn a_live_target_run_ends_at_rest_at_the_last_target() {
        let src = "let r = simulate(crane(), target(), #{ x_target: [[0, 0.6], [1.0, 0.3], [2, 1.2]], t_end: 12, dt_out: 0.01 }); ";
        let x = float(&format!("{src} r[\"x\"][r.len - 1]"));
        assert!((x - 1.2).abs() < 1e-6, "x = {x}");
        assert_eq!(float(&format!("{src} r.legs.len()")), 3.0);
        // the linear design model's rest leaves the nonlinear plant's own beat: 1 to 1.6 % of
        // TORB's residual averaged over the seconds after the arrival
        assert!(float(&format!("{src} r.residual_percent")) < 2.0);
        let v = float(
            "let r = simulate(crane(), joystick(#{ live_shaper: \"zv\" }), #{ v_demand: [[0, 0.2], [2, 0]], dt_out: 0.01 }); r[\"v\"][r.len - 1]",
        );
        assert!(v.abs() < 1e-9, "v = {v}");
    }

    // simulate is a binding of the command line's build
    #[cfg(feature = "cli")]
    #[test]
    fn bad_live_schedules_and_options_name_what_is_allowed() {
        let err = |src: &str| eval(src).unwrap_err();
        let e = err("simulate(crane(), target(), #{ x_target: [[0.5, 0.6]] })");
        assert!(e.contains("first pair at t = 0"), "{e}");
        let e = err("simulate(crane(), target(), #{ x_target: [[0, 0.6], [0, 0.3]] })");
        assert!(e.contains("strictly ascending"), "{e}");
        let e = err("simulate(crane(), target(), #{ x_target: [0, 0.6] })");
        assert!(e.contains("pair [t, x_target]"), "{e}");
        let e = err("simulate(crane(), target(), #{ x_target: 0.6 })");
        assert!(e.contains("array of [t, x_target] pairs"), "{e}");
        let e = err("simulate(crane(), target())");
        assert!(e.contains("needs the option x_target"), "{e}");
        let e = err("simulate(crane(), target(), #{ v_demand: [[0, 0.1]] })");
        assert!(e.contains("x_target, not v_demand"), "{e}");
        let e = err("simulate(crane(), torb(), #{ x_target: [[0, 0.1]] })");
        assert!(e.contains("for live commands"), "{e}");
        let e = err("joystick(#{ live_shaper: \"zz\" })");
        assert!(e.contains("zv, zvd"), "{e}");
        let e = err("target(#{ grid: 0.01 })");
        assert!(e.contains("dtau_grid"), "{e}");
        let e = err("simulate(crane(), target(), #{ x_target: [[0, 0.1]], theta_0: 0.1 })");
        assert!(e.contains("starts at rest"), "{e}");
    }
}
