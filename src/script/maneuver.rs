//! Maneuvers of several legs: `move_to(x, command)`, `dwell(seconds)`,
//! `set_level(h)`, joined with `+` or called as methods:
//!
//! ```rhai
//! let m = move_to(0.6, msic()) + dwell(2) + set_level(0.1) + move_to(0, msic());
//! m.dwell(1);
//! ```

use super::command::ScriptCommand;
use super::values::{RResult, fail, number};
use crate::command::{Leg, MAX_LEGS};
use rhai::{CustomType, Dynamic, TypeBuilder};
use std::sync::Arc;

/// A sequence of legs, from the jib's start position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScriptManeuver(pub Legs);

/// A persistent list of legs: cloning it and joining two are O(1), so a maneuver built leg
/// by leg in a loop (`m = m + dwell(1)`, `m.dwell(1)`) costs linear time, not quadratic (rhai
/// clones a value at every `+` and every method return). At most [`MAX_LEGS`] legs.
#[derive(Clone, Debug, Default)]
pub struct Legs(Option<Arc<Node>>);

#[derive(Debug)]
enum Node {
    Leaf(Leg),
    /// Both sides non-empty; `len` legs in all.
    Join {
        left: Arc<Node>,
        right: Arc<Node>,
        len: usize,
    },
}

impl Node {
    fn len(&self) -> usize {
        match self {
            Node::Leaf(_) => 1,
            Node::Join { len, .. } => *len,
        }
    }
}

impl Legs {
    /// Number of legs.
    pub fn len(&self) -> usize {
        self.0.as_ref().map_or(0, |n| n.len())
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_none()
    }

    fn leaf(leg: Leg) -> Self {
        Legs(Some(Arc::new(Node::Leaf(leg))))
    }

    /// `self` followed by `other`, refused beyond [`MAX_LEGS`] legs.
    pub fn join(&self, other: &Legs) -> Result<Legs, String> {
        let len = self.len() + other.len();
        if len > MAX_LEGS {
            return Err(format!(
                "a maneuver of {len} legs is not allowed: it must have at most {MAX_LEGS} legs \
                 (the limit of legs per maneuver)"
            ));
        }
        Ok(match (&self.0, &other.0) {
            (None, _) => other.clone(),
            (_, None) => self.clone(),
            (Some(l), Some(r)) => Legs(Some(Arc::new(Node::Join { left: l.clone(), right: r.clone(), len }))),
        })
    }

    /// The legs in order (iteratively: a list built leg by leg is a deep left-leaning tree).
    pub fn to_vec(&self) -> Vec<Leg> {
        let mut out = Vec::with_capacity(self.len());
        let mut stack: Vec<&Node> = self.0.as_deref().into_iter().collect();
        while let Some(node) = stack.pop() {
            match node {
                Node::Leaf(leg) => out.push(leg.clone()),
                Node::Join { left, right, .. } => {
                    stack.push(right);
                    stack.push(left);
                }
            }
        }
        out
    }
}

impl PartialEq for Legs {
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && self.to_vec() == other.to_vec()
    }
}

impl From<Vec<Leg>> for Legs {
    /// A balanced tree of `legs` (not checked against [`MAX_LEGS`]: [`crate::command::plan_legs`] is).
    fn from(legs: Vec<Leg>) -> Self {
        fn build(legs: &[Leg]) -> Option<Arc<Node>> {
            match legs {
                [] => None,
                [leg] => Some(Arc::new(Node::Leaf(leg.clone()))),
                _ => {
                    let (a, b) = legs.split_at(legs.len() / 2);
                    Some(Arc::new(Node::Join { left: build(a)?, right: build(b)?, len: legs.len() }))
                }
            }
        }
        Legs(build(&legs))
    }
}

impl ScriptManeuver {
    /// The legs in order.
    pub fn legs(&self) -> Vec<Leg> {
        self.0.to_vec()
    }
}

fn move_leg(x: &Dynamic, c: &ScriptCommand) -> RResult<Leg> {
    Ok(Leg::MoveTo { to: number(x, "move_to's position x [m]")?, spec: c.0.clone() })
}

fn dwell_leg(s: &Dynamic) -> RResult<Leg> {
    Ok(Leg::Dwell { duration: number(s, "dwell's duration [s]")? })
}

fn level_leg(h: &Dynamic) -> RResult<Leg> {
    Ok(Leg::SetLevel { level: number(h, "set_level's liquid level h [m]")? })
}

impl ScriptManeuver {
    fn push(&mut self, leg: Leg) -> RResult<ScriptManeuver> {
        self.0 = self.0.join(&Legs::leaf(leg)).or_else(fail)?;
        Ok(self.clone())
    }
}

impl CustomType for ScriptManeuver {
    fn build(mut b: TypeBuilder<Self>) {
        b.with_name("Maneuver")
            .with_fn("maneuver", ScriptManeuver::default)
            .with_fn("move_to", |x: Dynamic, c: ScriptCommand| -> RResult<ScriptManeuver> {
                Ok(ScriptManeuver(Legs::leaf(move_leg(&x, &c)?)))
            })
            .with_fn("dwell", |s: Dynamic| -> RResult<ScriptManeuver> {
                Ok(ScriptManeuver(Legs::leaf(dwell_leg(&s)?)))
            })
            .with_fn("set_level", |h: Dynamic| -> RResult<ScriptManeuver> {
                Ok(ScriptManeuver(Legs::leaf(level_leg(&h)?)))
            })
            .with_fn(
                "move_to",
                |m: &mut ScriptManeuver, x: Dynamic, c: ScriptCommand| -> RResult<ScriptManeuver> {
                    m.push(move_leg(&x, &c)?)
                },
            )
            .with_fn("dwell", |m: &mut ScriptManeuver, s: Dynamic| -> RResult<ScriptManeuver> {
                m.push(dwell_leg(&s)?)
            })
            .with_fn("set_level", |m: &mut ScriptManeuver, h: Dynamic| -> RResult<ScriptManeuver> {
                m.push(level_leg(&h)?)
            })
            .with_fn("+", |a: ScriptManeuver, b: ScriptManeuver| -> RResult<ScriptManeuver> {
                Ok(ScriptManeuver(a.0.join(&b.0).or_else(fail)?))
            })
            .with_fn("+=", |a: &mut ScriptManeuver, b: ScriptManeuver| -> RResult<()> {
                a.0 = a.0.join(&b.0).or_else(fail)?;
                Ok(())
            })
            .with_get("legs", |m: &mut ScriptManeuver| m.0.len() as rhai::INT)
            .with_fn("to_string", |m: &mut ScriptManeuver| {
                let legs: Vec<String> = m
                    .legs()
                    .iter()
                    .map(|l| match l {
                        Leg::MoveTo { to, spec } => {
                            format!("move_to({to}, {:?})", spec.command).to_lowercase()
                        }
                        Leg::Dwell { duration } => format!("dwell({duration})"),
                        Leg::SetLevel { level } => format!("set_level({level})"),
                    })
                    .collect();
                legs.join(" + ")
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::script::testing::eval;

    fn legs(src: &str) -> Vec<Leg> {
        eval(src).unwrap_or_else(|e| panic!("{e}")).cast::<ScriptManeuver>().legs()
    }

    #[test]
    fn legs_join_with_plus_and_as_methods() {
        let a = legs("move_to(0.6, msic()) + dwell(2) + set_level(0.1) + move_to(0, torb())");
        let b = legs(
            "let m = maneuver(); m.move_to(0.6, msic()); m.dwell(2); m.set_level(0.1); m.move_to(0, torb()); m",
        );
        assert_eq!(a, b);
        assert_eq!(a.len(), 4);
        assert_eq!(a[1], Leg::Dwell { duration: 2.0 });
        assert_eq!(a[2], Leg::SetLevel { level: 0.1 });
    }

    #[test]
    fn integers_are_accepted_where_floats_are_meant() {
        assert_eq!(legs("move_to(1, torb())"), legs("move_to(1.0, torb())"));
        assert_eq!(legs("dwell(3)")[0], Leg::Dwell { duration: 3.0 });
    }

    #[test]
    fn a_non_number_is_a_clear_error() {
        let err = eval("dwell(\"long\")").unwrap_err();
        assert!(err.contains("dwell's duration [s] must be a number"), "{err}");
    }
}
