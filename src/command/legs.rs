//! Maneuvers of several legs: moves to absolute jib positions (either
//! direction), dwells, and changes of the liquid level between legs (a ladle
//! filled or emptied). Each move is designed as a rest-to-rest command for
//! its own distance at the level in force when it starts; the legs are then
//! laid end to end into one command, with the plant of each level taking over
//! at the time its level is set.

use super::error::DesignError;
use super::plan::{DesignSpec, DetailedPlan, Plan, PlanDetail, plan_detailed};
use super::profile::Command;
use crate::model::{Equivalent, ModelKind, Params, Plant};
use serde::{Deserialize, Serialize};

/// Most legs a maneuver may have.
///
/// Every move is designed on its own (an MSIC scan, milliseconds at many modes) and twice more
/// for the TORB comparison of its residual, so the design of a maneuver costs a few seconds at
/// this count. A thousand legs is hundreds of pick-and-place cycles in one script; a
/// maneuver built in a loop past that is a runaway loop, not a plan.
pub const MAX_LEGS: usize = 1000;

/// One leg of a maneuver.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Leg {
    /// Move the jib to the absolute position `to` \[m\] with the command `spec` designs.
    MoveTo { to: f64, spec: DesignSpec },
    /// Hold the jib still for `duration` \[s\].
    Dwell { duration: f64 },
    /// The liquid level becomes `level` \[m\] (0 < level < H); later legs are designed for it.
    SetLevel { level: f64 },
}

/// What a leg became once planned.
#[derive(Clone, Debug, PartialEq)]
pub struct LegReport {
    /// The leg as given.
    pub leg: Leg,
    /// When it starts and ends \[s\].
    pub start: f64,
    pub end: f64,
    /// Jib position at its start and end \[m\].
    pub from: f64,
    pub to: f64,
    /// Liquid level during the leg \[m\].
    pub level: f64,
    /// The rest-to-rest design of a move (None for a dwell, a level change or a move of length 0).
    pub plan: Option<Plan>,
    /// What else the move's design found (the robust command's worst case, a shaper's
    /// impulses, …); None where `plan` is None.
    pub detail: Option<PlanDetail>,
}

/// A planned multi-leg maneuver.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    /// All legs as one command, jib position relative to the start position.
    pub command: Command,
    /// Jib position at t = 0 \[m\].
    pub start: f64,
    /// The plant of each level after the first, with the time it takes over.
    pub level_changes: Vec<(f64, f64)>,
    pub legs: Vec<LegReport>,
}

impl Schedule {
    /// The plants for [`crate::sim::Simulation::with_plant_changes`]: `p` at each later level.
    pub fn plant_changes(&self, p: &Params, kind: ModelKind) -> Vec<(f64, Plant)> {
        self.level_changes
            .iter()
            .map(|&(t, level)| (t, Plant::new(Equivalent::new(&Params { level, ..p.clone() }), kind)))
            .collect()
    }

    /// Total duration \[s\].
    pub fn duration(&self) -> f64 {
        self.command.duration()
    }
}

/// Plans `legs` for the plant `p` starting at jib position `start` with plant state `x0`
/// (`x0` is used for re-planning the first move only: later legs start from a state the
/// simulation has yet to find).
pub fn plan_legs(p: &Params, legs: &[Leg], start: f64, x0: &[f64]) -> Result<Schedule, DesignError> {
    p.validate()?;
    check_leg_count(legs.len())?;
    let mut params = p.clone();
    let mut parts: Vec<(Command, f64)> = Vec::new();
    let mut reports = Vec::new();
    let mut level_changes = Vec::new();
    let (mut t, mut x) = (0.0, start);
    for (index, leg) in legs.iter().enumerate() {
        let at = |source: DesignError| DesignError::Leg {
            index: index + 1,
            leg: describe(leg),
            source: Box::new(source),
        };
        let (command, sign, to, leg_plan, detail) = match leg {
            Leg::MoveTo { to, spec } => {
                if !to.is_finite() {
                    return Err(at(DesignError::setting("to", *to, "a finite position in m")));
                }
                let distance = (to - x).abs();
                if distance == 0.0 {
                    (Command::dwell(0.0), 1.0, *to, None, None)
                } else {
                    let first = parts.iter().all(|(c, _)| c.duration() == 0.0);
                    let DetailedPlan { plan, detail } = plan_detailed(
                        &Params { distance, ..params.clone() },
                        spec,
                        if first { x0 } else { &[] },
                    )
                    .map_err(at)?;
                    (plan.command.clone(), (to - x).signum(), *to, Some(plan), Some(detail))
                }
            }
            Leg::Dwell { duration } => {
                if !(duration.is_finite() && *duration >= 0.0) {
                    return Err(at(DesignError::setting("dwell", *duration, "a finite duration >= 0 s")));
                }
                (Command::dwell(*duration), 1.0, x, None, None)
            }
            Leg::SetLevel { level } => {
                let next = Params { level: *level, ..params.clone() };
                next.validate().map_err(|e| at(e.into()))?;
                params = next;
                level_changes.push((t, *level));
                (Command::dwell(0.0), 1.0, x, None, None)
            }
        };
        let end = t + command.duration();
        reports.push(LegReport {
            leg: leg.clone(),
            start: t,
            end,
            from: x,
            to,
            level: params.level,
            plan: leg_plan,
            detail,
        });
        parts.push((command, sign));
        t = end;
        x = to;
    }
    let command = match parts.as_slice() {
        // a single move forward is its own design, not re-integrated piece by piece
        [(c, k)] if *k == 1.0 => c.clone(),
        _ => Command::concatenate(parts.iter().map(|(c, k)| (c, *k))),
    };
    Ok(Schedule { command, start, level_changes, legs: reports })
}

/// Refuses more than [`MAX_LEGS`] legs.
pub fn check_leg_count(legs: usize) -> Result<(), DesignError> {
    if legs > MAX_LEGS {
        return Err(DesignError::setting(
            "legs",
            legs as f64,
            format!("at most {MAX_LEGS} legs in one maneuver (the limit of legs per maneuver)"),
        ));
    }
    Ok(())
}

fn describe(leg: &Leg) -> String {
    match leg {
        Leg::MoveTo { to, .. } => format!("move_to({to})"),
        Leg::Dwell { duration } => format!("dwell({duration})"),
        Leg::SetLevel { level } => format!("set_level({level})"),
    }
}
