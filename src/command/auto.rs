//! `command = auto`: the fastest command of the catalogue whose worst residual over the
//! robust command's sampled plants is within `robust_tol`.
//!
//! Every other designed command (torb, msic, sine, zvmm, tozv, the standard shapers and
//! robust over `robust_h`/`robust_a`) is designed with the same settings, then run on the
//! linear model of each sampled plant (`h_design (1 ± robust_h)` × `a_design (1 ± robust_a)`,
//! `robust_samples` per range, the plants the robust command is designed over) exactly, in
//! modal form ([`linear_end_state`]); its residual at its end (eq. 15) is measured in percent
//! of TORB's on the same plant, the measure of `robust_worst`. The shortest `T` within the
//! tolerance wins; on a tie the catalogue's order decides. A command that cannot be designed
//! on the crane is left out and its reason kept. The work is bounded before it starts
//! ([`super::bounds`]): every candidate's own bound, and the robust program within what the
//! others leave of [`super::bounds::MAX_AUTO_SECONDS`] (else robust is left out, and says why).

use super::catalog::{COMMANDS, CommandKind};
use super::error::DesignError;
use super::plan::{DesignSpec, DetailedPlan, PlanDetail, plan_detailed};
use super::profile::{Command, linear_end_state};
use super::robust::range;
use super::torb::torb;
use crate::model::{Equivalent, Modal, ModelKind, Params, Plant, residual_amplitude};
use thiserror::Error;

/// What `auto` found.
#[derive(Clone, Debug, PartialEq)]
pub struct AutoDesign {
    /// The command it chose and that command's worst residual [% of TORB's].
    pub chosen: CommandKind,
    pub worst_percent: f64,
    /// The chosen command's own design findings.
    pub detail: Box<PlanDetail>,
    /// Every candidate in the catalogue's order, with what it did.
    pub tried: Vec<Tried>,
}

/// One candidate of `auto`.
#[derive(Clone, Debug, PartialEq)]
pub struct Tried {
    pub command: CommandKind,
    pub outcome: Outcome,
}

/// What became of a candidate.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Designed and measured: its maneuver time `T` \[s\] and worst residual [% of TORB's].
    Measured { duration: f64, worst: f64 },
    /// Designed, and not measured: no faster than the command chosen.
    Slower { duration: f64 },
    /// Not designed or not measured, and why.
    Refused(String),
}

/// Most pieces × sampled plants × modes `auto` measures one candidate on: the modal end state
/// takes one complex exponential per mode and switch time (a sine piece four per term), about
/// 2e-8 s each on the reference machine, so at most about 0.4 s a candidate.
pub const MAX_AUTO_EVALUATIONS: f64 = 2e7;

/// The measures of `command` on `samples` [exponentials], a piece of sines counting 4 per term.
fn evaluations(command: &Command, samples: &[Sample]) -> f64 {
    let pieces: usize = command
        .segments()
        .iter()
        .map(|s| match &s.shape {
            super::profile::Shape::Const(_) => 1,
            super::profile::Shape::Sines(terms) => 4 * terms.len(),
        })
        .sum();
    let modes = samples.first().map_or(0, |s| s.omega.len());
    pieces as f64 * samples.len() as f64 * modes as f64
}

/// No candidate holds the tolerance.
#[derive(Clone, Debug, PartialEq, Error)]
#[error(
    "command = auto: no command keeps the worst residual over the sampled plants (h = {h_lo:.4} .. \
     {h_hi:.4} m, a = {a_lo:.4} .. {a_hi:.4} m) within robust_tol = {tol} % of TORB's; the closest \
     is {closest} with {closest_percent:.3} %: widen robust_tol or narrow robust_h/robust_a",
    tol = crate::digits::significant(*.tol_percent, 6)
)]
pub struct AutoError {
    pub h_lo: f64,
    pub h_hi: f64,
    pub a_lo: f64,
    pub a_hi: f64,
    pub tol_percent: f64,
    pub closest: &'static str,
    pub closest_percent: f64,
}

/// One sampled plant: its modal form, frequencies and TORB's residual there.
struct Sample {
    modal: Modal,
    omega: Vec<f64>,
    level: f64,
    torb_residual: f64,
}

impl Sample {
    fn percent(&self, command: &Command) -> f64 {
        let end = linear_end_state(&self.modal, command);
        100.0 * residual_amplitude(&end, &self.omega, self.level) / self.torb_residual
    }
}

/// The worst residual of `command` over the plants `auto` samples for `spec` on the design
/// plant `dp` [% of TORB's on each].
pub fn worst_percent(dp: &Params, spec: &DesignSpec, command: &Command) -> Result<f64, DesignError> {
    let samples = samples(dp, spec)?;
    Ok(samples.iter().map(|s| s.percent(command)).fold(0.0, f64::max))
}

fn samples(dp: &Params, spec: &DesignSpec) -> Result<Vec<Sample>, DesignError> {
    let reference = torb(dp.distance, dp.v_max, dp.a_max)?;
    let mut out = Vec::new();
    for h in range(dp.level, spec.robust_h, spec.robust_samples) {
        for a in range(dp.cable, spec.robust_a, spec.robust_samples) {
            let p = Params { level: h, cable: a, ..dp.clone() };
            let plant = Plant::new(Equivalent::new(&p), ModelKind::Linear);
            let modal = Modal::new(&plant)?;
            let omega = modal.natural_frequencies();
            let end = linear_end_state(&modal, &reference);
            let torb_residual = residual_amplitude(&end, &omega, h);
            out.push(Sample { modal, omega, level: h, torb_residual });
        }
    }
    Ok(out)
}

/// The catalogue's commands `auto` chooses from: every one but itself.
pub fn candidates() -> impl Iterator<Item = CommandKind> {
    COMMANDS.iter().map(|e| e.kind).filter(|k| *k != CommandKind::Auto)
}

/// Designs `command = auto` on the plant `p` (checked, as is `spec`, by the caller).
pub fn auto(p: &Params, spec: &DesignSpec, x0: &[f64]) -> Result<DetailedPlan, DesignError> {
    // the settings that only shape the robust candidate's own search would not shape the choice
    for (name, v, why) in [
        (
            "spill_max",
            spec.spill_max,
            "0 for command = auto (it limits the robust command's spill alone; choose robust)",
        ),
        (
            "t_a_target",
            spec.t_a_target,
            "0 for command = auto (it fixes the robust command's stage; choose robust)",
        ),
    ] {
        if v != 0.0 {
            return Err(DesignError::setting(name, v, why));
        }
    }
    let dp = spec.design_params(p);
    let samples = samples(&dp, spec)?;
    let tol_percent = 100.0 * spec.robust_tol;
    // every candidate designed (each within its own bound), then measured fastest first: the
    // first within the tolerance is the choice, and the slower ones need no measure
    let mut designed: Vec<(CommandKind, Result<DetailedPlan, DesignError>)> = candidates()
        .map(|kind| {
            let fits = match kind {
                CommandKind::Robust => super::bounds::auto_robust_fits(p, spec),
                _ => Ok(()),
            };
            (kind, fits.and_then(|()| plan_detailed(p, &DesignSpec { command: kind, ..spec.clone() }, x0)))
        })
        .collect();
    let mut order: Vec<usize> = (0..designed.len()).collect();
    let duration = |d: &Result<DetailedPlan, DesignError>| {
        d.as_ref().map_or(f64::INFINITY, |d| d.plan.command.duration())
    };
    order.sort_by(|&x, &y| duration(&designed[x].1).total_cmp(&duration(&designed[y].1)));
    let mut outcomes: Vec<Option<Outcome>> = vec![None; designed.len()];
    let mut best: Option<(usize, f64)> = None;
    for &k in &order {
        let (_, d) = &designed[k];
        outcomes[k] = Some(match d {
            Err(e) => Outcome::Refused(e.to_string()),
            Ok(d) if best.is_some() => Outcome::Slower { duration: d.plan.command.duration() },
            Ok(d) => {
                let work = evaluations(&d.plan.command, &samples);
                if work > MAX_AUTO_EVALUATIONS {
                    Outcome::Refused(format!(
                        "not measured: its {} pieces on {} sampled plants of {} modes are {work:.4e} \
                         evaluations, above auto's {MAX_AUTO_EVALUATIONS:e}; sample fewer plants \
                         (robust_samples) or cancel fewer modes (shaper_modes, n_design)",
                        d.plan.command.segments().len(),
                        samples.len(),
                        samples.first().map_or(0, |s| s.omega.len()),
                    ))
                } else {
                    let worst = samples.iter().map(|smp| smp.percent(&d.plan.command)).fold(0.0, f64::max);
                    if worst <= tol_percent {
                        best = Some((k, worst));
                    }
                    Outcome::Measured { duration: d.plan.command.duration(), worst }
                }
            }
        });
    }
    let tried: Vec<Tried> = designed
        .iter()
        .zip(outcomes)
        .map(|((kind, _), o)| Tried { command: *kind, outcome: o.expect("every candidate has an outcome") })
        .collect();
    let best = best.map(|(k, worst)| {
        let (kind, d) = designed.swap_remove(k);
        (d.expect("the choice was designed"), kind, worst)
    });
    let Some((d, chosen, worst_percent)) = best else {
        let (closest, closest_percent) = tried
            .iter()
            .filter_map(|t| match t.outcome {
                Outcome::Measured { worst, .. } => Some((t.command.name(), worst)),
                Outcome::Slower { .. } | Outcome::Refused(_) => None,
            })
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap_or(("none (no command could be designed)", f64::NAN));
        let h = range(dp.level, spec.robust_h, spec.robust_samples);
        let a = range(dp.cable, spec.robust_a, spec.robust_samples);
        return Err(DesignError::Auto(Box::new(AutoError {
            h_lo: h[0],
            h_hi: h[h.len() - 1],
            a_lo: a[0],
            a_hi: a[a.len() - 1],
            tol_percent,
            closest,
            closest_percent,
        })));
    };
    let detail = PlanDetail::Auto(AutoDesign { chosen, worst_percent, detail: Box::new(d.detail), tried });
    Ok(DetailedPlan { plan: d.plan, detail })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::profile::{Shape, Sine, linear_state_at};

    fn table1() -> Params {
        Params::default()
    }

    fn linear(p: &Params) -> Plant {
        Plant::new(Equivalent::new(p), ModelKind::Linear)
    }

    fn designed(kind: CommandKind, p: &Params) -> DetailedPlan {
        plan_detailed(p, &DesignSpec { command: kind, ..DesignSpec::default() }, &[]).unwrap()
    }

    fn distance(x: &[f64], y: &[f64]) -> f64 {
        x.iter().zip(y).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt()
    }

    fn norm(x: &[f64]) -> f64 {
        x.iter().map(|a| a * a).sum::<f64>().sqrt()
    }

    /// The modal end state is the ZOH end state for every piecewise-constant command (two
    /// exact solutions of one linear system), and a fine midpoint sampling of a smooth one.
    #[test]
    fn the_modal_end_state_is_the_exact_one_for_steps_and_sines() {
        let p = Params { n_modes: 3, ..table1() };
        let plant = linear(&p);
        let modal = Modal::new(&plant).unwrap();
        let rest = vec![0.0; plant.state_len()];
        // the scale of an end state: TORB's (MSIC's and TO ZV's are zero to rounding)
        let torb = designed(CommandKind::Torb, &p).plan.command;
        let scale = norm(&linear_state_at(&plant, &torb, &rest, torb.duration()));
        for kind in [
            CommandKind::Torb,
            CommandKind::Msic,
            CommandKind::ToZv,
            CommandKind::Shaped(crate::command::ShaperKind::Zvd),
        ] {
            let c = designed(kind, &p).plan.command;
            let want = linear_state_at(&plant, &c, &rest, c.duration());
            let got = linear_end_state(&modal, &c);
            assert!(distance(&got, &want) <= 1e-10 * scale, "{}: {got:?} vs {want:?}", kind.name());
        }
        // a sine stage: sampled at 20 µs midpoints the ZOH's error is O(h²) of the input
        let smooth = Command::from_pieces(
            [
                (
                    1.3,
                    Shape::Sines(vec![
                        Sine { amplitude: 0.4, omega: 2.1, phase: 0.3 },
                        Sine { amplitude: -0.2, omega: 7.9, phase: -1.1 },
                    ]),
                ),
                (0.7, Shape::Const(0.25)),
            ],
            1.3,
        );
        let h: f64 = 2e-5;
        let steps = (1.3 / h).round() as usize;
        let sampled = Command::from_pieces(
            (0..steps)
                .map(|k| (h, Shape::Const(smooth.accel((k as f64 + 0.5) * h))))
                .chain([(0.7, Shape::Const(0.25))]),
            1.3,
        );
        let want = linear_state_at(&plant, &sampled, &rest, sampled.duration());
        let got = linear_end_state(&modal, &smooth);
        assert!(distance(&got, &want) <= 1e-7 * norm(&want), "{got:?} vs {want:?}");
    }

    /// The robust candidate's worst case as auto measures it (modal integrals of the command)
    /// is the one the robust design computed (its ZOH end maps over the same plants).
    #[test]
    fn auto_measures_the_robust_command_as_robust_does() {
        for (p, robust_h, robust_a) in [(table1(), 0.3, 0.0), (Params { n_modes: 2, ..table1() }, 0.2, 0.1)] {
            let spec = DesignSpec {
                command: CommandKind::Robust,
                robust_h,
                robust_a,
                robust_samples: 3,
                ..DesignSpec::default()
            };
            let d = plan_detailed(&p, &spec, &[]).unwrap();
            let PlanDetail::Robust(r) = &d.detail else { panic!("robust's findings") };
            let got = worst_percent(&p, &spec, &d.plan.command).unwrap();
            assert!((got - r.worst_percent).abs() <= 1e-7 * r.worst_percent, "{got} vs {}", r.worst_percent);
        }
    }

    fn auto_design(p: &Params, spec: &DesignSpec) -> (DetailedPlan, AutoDesign) {
        let d = plan_detailed(p, &DesignSpec { command: CommandKind::Auto, ..spec.clone() }, &[]).unwrap();
        let PlanDetail::Auto(a) = d.detail.clone() else { panic!("auto's findings") };
        (d, a)
    }

    /// The choice is the definition: within the tolerance, and every faster command that was
    /// designed is outside it; every other command was tried once, in the catalogue's order.
    #[test]
    fn auto_chooses_the_fastest_command_within_the_tolerance() {
        for (robust_h, robust_a, tol) in [(0.3, 0.0, 0.05), (0.1, 0.05, 0.1), (0.0, 0.0, 0.02)] {
            let spec = DesignSpec {
                robust_h,
                robust_a,
                robust_tol: tol,
                robust_samples: 5,
                ..DesignSpec::default()
            };
            let (d, a) = auto_design(&table1(), &spec);
            let order: Vec<CommandKind> = a.tried.iter().map(|t| t.command).collect();
            assert_eq!(order, candidates().collect::<Vec<_>>());
            assert!(a.worst_percent <= 100.0 * tol);
            let t_chosen = d.plan.command.duration();
            // the choice by brute force: every candidate designed and measured
            let p = table1();
            for t in &a.tried {
                let Ok(own) = plan_detailed(&p, &DesignSpec { command: t.command, ..spec.clone() }, &[])
                else {
                    assert!(matches!(t.outcome, Outcome::Refused(_)), "{}", t.command.name());
                    continue;
                };
                let duration = own.plan.command.duration();
                let worst = worst_percent(&p, &spec, &own.plan.command).unwrap();
                if duration < t_chosen {
                    assert!(worst > 100.0 * tol, "{} is faster and within the tolerance", t.command.name());
                    assert_eq!(t.outcome, Outcome::Measured { duration, worst }, "{}", t.command.name());
                }
                if t.command == a.chosen {
                    assert_eq!(t.outcome, Outcome::Measured { duration: t_chosen, worst: a.worst_percent });
                    assert_eq!(worst, a.worst_percent);
                } else if duration > t_chosen {
                    assert_eq!(t.outcome, Outcome::Slower { duration }, "{}", t.command.name());
                }
            }
            // the chosen command is the one designed by itself
            let alone = designed_with(a.chosen, &spec);
            assert_eq!(alone.plan.command, d.plan.command, "{}", a.chosen.name());
            assert_eq!(a.detail.worst_percent(), alone.detail.worst_percent());
        }
    }

    fn designed_with(kind: CommandKind, spec: &DesignSpec) -> DetailedPlan {
        plan_detailed(&table1(), &DesignSpec { command: kind, ..spec.clone() }, &[]).unwrap()
    }

    /// TORB is the time-optimal rest-to-rest move of the rigid body: no command is faster, and
    /// it leaves 100 % of its own residual, so a tolerance of 100 % on the nominal plant
    /// chooses it.
    #[test]
    fn a_tolerance_of_torbs_own_residual_chooses_torb() {
        let spec = DesignSpec { robust_h: 0.0, robust_a: 0.0, robust_tol: 1.0, ..DesignSpec::default() };
        let (d, a) = auto_design(&table1(), &spec);
        assert_eq!(a.chosen, CommandKind::Torb);
        assert!((a.worst_percent - 100.0).abs() < 1e-9, "{}", a.worst_percent);
        let p = table1();
        // bang-coast-bang at v_max: T = d/v_max + v_max/a_max
        assert!((d.plan.command.duration() - (p.distance / p.v_max + p.v_max / p.a_max)).abs() < 1e-12);
    }

    #[test]
    fn settings_auto_would_not_use_are_refused_by_name() {
        for (spec, name) in [
            (DesignSpec { spill_max: 0.01, ..DesignSpec::default() }, "spill_max"),
            (DesignSpec { t_a_target: 2.0, ..DesignSpec::default() }, "t_a_target"),
            (DesignSpec { robust_tol: 0.0, ..DesignSpec::default() }, "robust_tol"),
            (DesignSpec { robust_h: 0.95, ..DesignSpec::default() }, "robust_h"),
            (DesignSpec { replan: true, ..DesignSpec::default() }, "replan"),
        ] {
            let e = plan_detailed(&table1(), &DesignSpec { command: CommandKind::Auto, ..spec }, &[])
                .unwrap_err();
            assert!(e.to_string().contains(name), "{name}: {e}");
        }
    }

    /// A tolerance no command holds names the closest one, and its worst case is the
    /// smallest of the candidates'.
    #[test]
    fn no_command_within_the_tolerance_names_the_closest() {
        let spec = DesignSpec {
            command: CommandKind::Auto,
            robust_h: 0.6,
            robust_tol: 1e-9,
            // 33 steps of 0.1 s cannot bring 25 plants' two modes to rest together
            dtau_grid: 0.1,
            robust_samples: 25,
            ..DesignSpec::default()
        };
        let Err(e) = plan_detailed(&table1(), &spec, &[]) else { panic!("a design within 1e-7 %") };
        let DesignError::Auto(a) = &e else { panic!("{e}") };
        assert!(a.closest_percent > 1e-7, "{e}");
        assert!(
            e.to_string().contains("within robust_tol = 1e-7 %") && e.to_string().contains(a.closest),
            "{e}"
        );
        let p = table1();
        for kind in candidates() {
            if let Ok(d) = plan_detailed(&p, &DesignSpec { command: kind, ..spec.clone() }, &[]) {
                assert!(
                    worst_percent(&p, &spec, &d.plan.command).unwrap() >= a.closest_percent,
                    "{}",
                    kind.name()
                );
            }
        }
    }

    /// Auto designs robust among the others: a robust program too large for what they leave of
    /// the auto bound is not started, and the candidate says why, naming the settings that make
    /// it large; the others are still designed and the choice is made among them.
    #[test]
    fn a_robust_program_too_large_for_auto_is_left_out_before_it_starts() {
        let spec = DesignSpec {
            command: CommandKind::Auto,
            robust_h: 0.2,
            robust_a: 0.2,
            robust_samples: 25,
            robust_tol: 0.5,
            ..DesignSpec::default()
        };
        let p = table1();
        let alone =
            crate::command::bounds::check(&p, &DesignSpec { command: CommandKind::Robust, ..spec.clone() });
        assert!(alone.is_err(), "625 plants are too many for robust alone too");
        let started = std::time::Instant::now();
        let (_, a) = auto_design(&p, &spec);
        assert!(started.elapsed().as_secs_f64() < 60.0, "a hang, not the bound");
        let robust = a.tried.iter().find(|t| t.command == CommandKind::Robust).unwrap();
        let Outcome::Refused(why) = &robust.outcome else { panic!("robust was designed") };
        assert!(
            why.starts_with("auto (designing robust among the others)") && why.contains("robust_samples"),
            "{why}"
        );
        assert_ne!(a.chosen, CommandKind::Robust);
        assert!(a.worst_percent <= 50.0);
    }
}
