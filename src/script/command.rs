//! Commands for a move: `torb()`, `msic(#{ dtau: 0.24, decel: "mirrored", n_design: 1 })`,
//! and the comparison commands `sine()` (eq. 12), `zvmm()` (eq. 13), `tozv()` (eq. 14) and
//! the standard shapers applied to TORB, `zv()`, `zvd()`, `zvdd()`, `ei()`, `ei2()`,
//! `mzv()`, and the robust spill-limited `robust()` (a cone program). Each also takes a map of the core's `DesignSpec` fields, e.g.
//! `sine(#{ sine_terms: 8 })`, `ei(#{ v_tol: 0.02 })`, `zv(#{ shaper_modes: 1 })`.
//! `command.updated(#{ n_design: 3 })` is a copy with some options changed.
//! A command value is a design recipe (the core's `DesignSpec`); it is
//! designed for each move's distance and the level in force when used.

use super::values::{RResult, fail, from_map, number};
use crate::command::{
    COMMANDS, CommandKind, DEFAULT_CORRECTION, DesignSpec, MAX_ROBUST_SAMPLES, ReplanSpec, RobustReplan,
    ShaperKind,
};
use crate::registry::{self, Config, Kind, Value};
use rhai::{CustomType, Map, TypeBuilder};

/// How a move is commanded.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptCommand(pub DesignSpec);

impl ScriptCommand {
    /// The default design of `kind`.
    fn plain(kind: CommandKind) -> ScriptCommand {
        ScriptCommand(DesignSpec { command: kind, ..DesignSpec::default() })
    }

    /// `kind` with the `DesignSpec` fields of `map` (an unknown key is an error naming it).
    fn of(kind: CommandKind, map: &Map) -> RResult<ScriptCommand> {
        let base = DesignSpec { command: kind, ..DesignSpec::default() };
        let mut spec: DesignSpec = from_map(&base, map, kind.name())?;
        spec.command = kind;
        Ok(ScriptCommand(spec))
    }

    /// The command and its design options, as `to_string` shows it (also a default label):
    /// its name and the catalogue's options with their values, e.g.
    /// `zv(shaper_modes = all, n_design = 0)`.
    pub fn describe(&self) -> String {
        let config = Config { spec: self.0.clone(), ..Config::default() };
        let entry = self.0.command.entry();
        let shown: Vec<String> = entry
            .options
            .iter()
            .filter_map(|name| registry::setting(name))
            .map(|s| {
                let text = match (s.kind, s.read(&config)) {
                    (Kind::Choice { of, .. }, Value::Integer(v)) => {
                        of.by_value(v).map_or(v.to_string(), |i| i.name.to_string())
                    }
                    (_, v) if v == Value::Real(0.0) || v == Value::Integer(0) => ZERO_MEANS
                        .iter()
                        .find(|(n, _)| *n == s.name)
                        .map_or(v.to_string(), |(_, w)| w.to_string()),
                    (_, v) => v.to_string(),
                };
                format!("{} = {text}", s.name)
            })
            .collect();
        format!("{}({})", entry.name, shown.join(", "))
    }
}

/// What 0 means for the options that `to_string` shows in words.
const ZERO_MEANS: [(&str, &str); 3] =
    [("dtau", "smallest"), ("t_a_target", "fastest"), ("shaper_modes", "all")];

impl CustomType for ScriptCommand {
    fn build(mut b: TypeBuilder<Self>) {
        b.with_name("Command");
        // one constructor pair per command of the catalogue: `zv()`, `zv(#{ .. })`, …
        for entry in &COMMANDS {
            let kind = entry.kind;
            b.with_fn(entry.name, move || ScriptCommand::plain(kind))
                .with_fn(entry.name, move |map: Map| ScriptCommand::of(kind, &map));
        }
        b.with_fn("updated", |c: &mut ScriptCommand, map: Map| -> RResult<ScriptCommand> {
            let kind = c.0.command;
            let mut spec: DesignSpec = from_map(&c.0, &map, kind.name())?;
            spec.command = kind;
            Ok(ScriptCommand(spec))
        })
        .with_get("kind", |c: &mut ScriptCommand| c.0.command.name().to_string())
        .with_get("dtau", |c: &mut ScriptCommand| c.0.dtau)
        .with_fn("to_string", |c: &mut ScriptCommand| c.describe());
    }
}

/// A live command for `simulate(crane, live, #{ x_target: [[t, x], ..] })` or
/// `#{ v_demand: [[t, v], ..] }`: `target(#{ dtau_grid, robust_h, robust_a, robust_samples,
/// robust_tol })` re-plans from the simulated state to each new target;
/// `joystick(#{ live_shaper: "zvd", v_tol, live_dt })` shapes a speed demand sample by sample.
#[derive(Clone, Debug, PartialEq)]
pub enum ScriptLive {
    Target(ReplanSpec),
    Joystick { shaper: ShaperKind, v_tol: f64, dt: f64 },
}

const TARGET_KEYS: &str =
    "dtau_grid, robust_h, robust_a, robust_samples, robust_tol, replan_interval, spill_max";
const JOYSTICK_KEYS: &str = "live_shaper, v_tol, live_dt";

impl ScriptLive {
    /// `target(map)`: the grid and the robustness of each re-plan (defaults: the MSIC's), and
    /// the interval of the corrections of a moving plan.
    fn target(map: &Map) -> RResult<ScriptLive> {
        let d = DesignSpec::default();
        let (mut grid, mut eps_h, mut eps_a, mut samples, mut tol) =
            (d.dtau_grid, 0.0, 0.0, d.robust_samples as f64, d.robust_tol);
        let (mut correction, mut spill_max) = (DEFAULT_CORRECTION, d.spill_max);
        for (k, v) in map {
            let k = k.as_str();
            let slot = match k {
                "dtau_grid" => &mut grid,
                "robust_h" => &mut eps_h,
                "robust_a" => &mut eps_a,
                "robust_samples" => &mut samples,
                "robust_tol" => &mut tol,
                "replan_interval" => &mut correction,
                "spill_max" => &mut spill_max,
                _ => return fail(format!("target: unknown option {k:?}; the options are {TARGET_KEYS}")),
            };
            *slot = number(v, k)?;
        }
        if !(samples.fract() == 0.0 && (1.0..=MAX_ROBUST_SAMPLES as f64).contains(&samples)) {
            return fail(format!(
                "target: robust_samples = {samples} is not allowed: it must be an integer from 1 to {MAX_ROBUST_SAMPLES}"
            ));
        }
        let robust = (eps_h != 0.0 || eps_a != 0.0).then_some(RobustReplan {
            eps_h,
            eps_a,
            samples: samples as usize,
            tol,
        });
        Ok(ScriptLive::Target(ReplanSpec { grid, robust, correction, spill_max }))
    }

    /// `joystick(map)`: the shaper (default ZVD), its `v_tol` and the sample step (0.01 s).
    fn joystick(map: &Map) -> RResult<ScriptLive> {
        let (mut shaper, mut v_tol, mut dt) = (ShaperKind::Zvd, DesignSpec::default().v_tol, 0.01);
        for (k, v) in map {
            let k = k.as_str();
            match k {
                "live_shaper" => {
                    let name = v.clone().into_string().unwrap_or_else(|_| v.to_string());
                    shaper = match ShaperKind::ALL.into_iter().find(|s| s.name() == name) {
                        Some(s) => s,
                        None => {
                            let names: Vec<&str> = ShaperKind::ALL.iter().map(|s| s.name()).collect();
                            return fail(format!(
                                "joystick: live_shaper = {name:?} is not allowed: use one of {}",
                                names.join(", ")
                            ));
                        }
                    }
                }
                "v_tol" => v_tol = number(v, k)?,
                "live_dt" => dt = number(v, k)?,
                _ => return fail(format!("joystick: unknown option {k:?}; the options are {JOYSTICK_KEYS}")),
            }
        }
        Ok(ScriptLive::Joystick { shaper, v_tol, dt })
    }

    /// `target(…)` or `joystick(…)` with its options.
    pub fn describe(&self) -> String {
        match self {
            ScriptLive::Target(s) => match &s.robust {
                None => format!("target(dtau_grid = {})", s.grid),
                Some(r) => format!(
                    "target(dtau_grid = {}, robust_h = {}, robust_a = {}, robust_samples = {}, robust_tol = {})",
                    s.grid, r.eps_h, r.eps_a, r.samples, r.tol
                ),
            },
            ScriptLive::Joystick { shaper, v_tol, dt } => {
                format!("joystick(live_shaper = {}, v_tol = {v_tol}, live_dt = {dt})", shaper.name())
            }
        }
    }
}

impl CustomType for ScriptLive {
    fn build(mut b: TypeBuilder<Self>) {
        b.with_name("LiveCommand")
            .with_fn("target", || ScriptLive::target(&Map::new()))
            .with_fn("target", |map: Map| ScriptLive::target(&map))
            .with_fn("joystick", || ScriptLive::joystick(&Map::new()))
            .with_fn("joystick", |map: Map| ScriptLive::joystick(&map))
            .with_get("kind", |c: &mut ScriptLive| {
                match c {
                    ScriptLive::Target(_) => "target",
                    ScriptLive::Joystick { .. } => "joystick",
                }
                .to_string()
            })
            .with_fn("to_string", |c: &mut ScriptLive| c.describe());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::{Decel, ShaperKind};
    #[cfg_attr(not(feature = "cli"), allow(unused_imports))]
    use crate::script::testing::{eval, float};

    fn spec(src: &str) -> DesignSpec {
        eval(src).unwrap_or_else(|e| panic!("{e}")).cast::<ScriptCommand>().0
    }

    #[test]
    fn torb_and_msic_defaults() {
        assert_eq!(spec("torb()").command, CommandKind::Torb);
        assert_eq!(spec("msic()"), DesignSpec::default());
    }

    #[test]
    fn msic_options_are_read_with_integers_allowed() {
        let s = spec("msic(#{ dtau: 0.24, decel: \"mirrored\", n_design: 1, h_design: 0.025 })");
        assert_eq!((s.dtau, s.decel, s.n_design, s.h_design), (0.24, Decel::Mirrored, 1, 0.025));
        assert_eq!(spec("msic(#{ dtau: 1 })").dtau, 1.0);
    }

    #[test]
    fn every_comparison_command_has_a_constructor_named_after_its_kind() {
        for kind in CommandKind::ALL {
            let s = spec(&format!("{}()", kind.name()));
            assert_eq!(s, DesignSpec { command: kind, ..DesignSpec::default() }, "{kind:?}");
            let name = eval(&format!("{}().kind", kind.name())).unwrap().into_string().unwrap();
            assert_eq!(name, kind.name());
        }
    }

    #[test]
    fn comparison_options_are_read_with_integers_allowed() {
        let s = spec("sine(#{ sine_terms: 8, sine_n: 10, sine_dtau: 0.05 })");
        assert_eq!((s.command, s.sine_terms, s.sine_n, s.sine_dtau), (CommandKind::Sine, 8, 10, 0.05));
        assert_eq!(spec("ei(#{ v_tol: 0.02 })").v_tol, 0.02);
        assert_eq!(spec("ei2(#{ v_tol: 1 })").v_tol, 1.0);
        let s = spec("zvd(#{ shaper_modes: 2, n_design: 3, h_design: 0.05 })");
        assert_eq!(
            (s.command, s.shaper_modes, s.n_design, s.h_design),
            (CommandKind::Shaped(ShaperKind::Zvd), 2, 3, 0.05)
        );
        assert_eq!(spec("tozv(#{ decel: \"mirrored\" })").decel, Decel::Mirrored);
        let err = eval("zv(#{ v_toll: 0.1 })").unwrap_err();
        assert!(err.contains("unknown field `v_toll`") && err.contains("zv"), "{err}");
    }

    #[test]
    fn to_string_shows_the_design_options() {
        let text = |src: &str| eval(&format!("{src}.to_string()")).unwrap().into_string().unwrap();
        assert_eq!(text("torb()"), "torb()");
        assert_eq!(text("zv()"), "zv(shaper_modes = all, n_design = 0)");
        assert_eq!(
            text("ei(#{ v_tol: 0.02, shaper_modes: 1 })"),
            "ei(v_tol = 0.02, shaper_modes = 1, n_design = 0)"
        );
        assert_eq!(text("sine()"), "sine(sine_terms = 6, sine_n = 30, sine_dtau = 0.03, decel = negated)");
        assert_eq!(text("tozv()"), "tozv(shaper_modes = all, n_design = 0)");
    }

    // simulate is a binding of the command line's build
    #[cfg(feature = "cli")]
    #[test]
    fn a_shaped_command_designs_and_simulates_to_rest_at_d() {
        for cmd in [
            "zv()",
            "zvd()",
            "zvdd()",
            "ei(#{ v_tol: 0.01 })",
            "ei2()",
            "mzv()",
            "zvmm()",
            "tozv()",
            "sine()",
        ] {
            let x = float(&format!("let r = simulate(crane(), {cmd}); r[\"x\"][r.len - 1]"));
            assert!((x - 0.6).abs() < 1e-9, "{cmd}: x = {x}");
            let pct = float(&format!("simulate(crane(), {cmd}).residual_percent"));
            assert!(pct < 5.0, "{cmd}: {pct} % of TORB's residual");
        }
    }

    // simulate is a binding of the command line's build
    #[cfg(feature = "cli")]
    #[test]
    fn an_infeasible_shaper_design_is_a_named_error() {
        let err = eval("simulate(crane(), zv(#{ shaper_modes: 5 }))").unwrap_err();
        assert!(err.contains("shaper_modes"), "{err}");
    }

    #[test]
    fn unknown_msic_option_is_named() {
        let err = eval("msic(#{ step: 0.2 })").unwrap_err();
        assert!(err.contains("unknown field `step`"), "{err}");
        let err = eval("msic(#{ decel: \"reversed\" })").unwrap_err();
        assert!(err.contains("reversed"), "{err}");
    }
}
