//! `simulate(crane, maneuver, #{ t_end: …, dt_out: … })` and what it returns:
//! a response whose columns scripts index (`r["theta"]`), with the metrics
//! `psi`, `T`, `residual`, `residual_torb`, `residual_percent`, `max_delta`,
//! `max_theta` and one map per leg (`r.legs`).

use super::command::ScriptCommand;
use super::crane::Crane;
use super::maneuver::ScriptManeuver;
use super::values::{RResult, fail, number, opt_string, record};
use crate::command::Leg;
use crate::model::{ModelKind, Params};
use crate::sim::{LegOutcome, Response, Rig, Sampled, Sampling, Tolerances, percent_of};
use rhai::{Array, CustomType, Dynamic, Map, TypeBuilder};
use std::sync::Arc;

/// How a run is made (the options map of `simulate`).
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// End of the run [s] (default: end of the maneuver + 2 s).
    pub t_end: Option<f64>,
    /// Output step [s].
    pub dt_out: f64,
    pub model: ModelKind,
    pub tolerances: Tolerances,
    /// Initial swing angle [rad], rate [rad/s] and first slosh displacement [m].
    pub theta_0: f64,
    pub theta_dot_0: f64,
    pub q1_0: f64,
    /// Jib start position [m].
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
        Ok(o)
    }

    fn initial_state(&self, n: usize) -> Vec<f64> {
        crate::model::initial_state(n, self.theta_0, self.theta_dot_0, self.q1_0)
    }
}

/// A simulated maneuver: the sampled response and its metrics.
#[derive(Clone, Debug)]
pub struct ScriptResponse {
    pub response: Arc<Response>,
    pub label: String,
    /// Duration of the maneuver [s] and end of the first acceleration stage [s].
    pub duration: f64,
    pub t_a: f64,
    pub legs: Vec<LegOutcome>,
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
    let Sampled { response, duration, t_a, legs } = Rig::new(p, opts.model, opts.tolerances)
        .and_then(|rig| rig.sampled(legs, opts.start, &x0, sampling))
        .map_err(|e| e.to_string())?;
    Ok(ScriptResponse {
        response: Arc::new(response),
        label: opts.label.clone().unwrap_or_default(),
        duration,
        t_a,
        legs,
    })
}

impl ScriptResponse {
    /// Ψ [mm] over the first acceleration stage.
    pub fn psi(&self) -> f64 {
        let r = &self.response;
        let k = r.t.partition_point(|&t| t <= self.t_a).max(1) - 1;
        r.psi().get(k).copied().unwrap_or(0.0)
    }

    /// The last move's residual and TORB's there.
    pub fn last_residual(&self) -> Option<(f64, f64)> {
        self.legs.iter().rev().find_map(|l| l.residual)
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

/// `simulate(crane, maneuver_or_command[, options])`.
pub fn simulate(crane: &Crane, what: &Dynamic, opts: &Map) -> RResult<ScriptResponse> {
    let legs = as_legs(what, crane)?;
    run(&crane.0, &legs, &RunOptions::from_map(opts)?)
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
    use crate::script::testing::{eval, float};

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

    #[test]
    fn a_move_back_ends_at_its_target() {
        let x = float(
            "let r = simulate(crane(), move_to(0.6, msic()) + dwell(1) + move_to(-0.2, msic()), #{ dt_out: 0.01 }); \
             r[\"x\"][r.len - 1]",
        );
        assert!((x + 0.2).abs() < 1e-12, "x = {x}");
    }

    #[test]
    fn unknown_option_lists_the_options() {
        let err = eval("simulate(crane(), torb(), #{ tend: 3 })").unwrap_err();
        assert!(err.contains("\"tend\"") && err.contains("t_end"), "{err}");
    }
}
