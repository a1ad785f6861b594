//! Every command, declared once: its name (the same in the FMU's `CommandKind`
//! enumeration, rhai's constructor, `crane --command` and serde), its FMU
//! enumeration value, its description, the design settings it reads and its
//! design function. The FMU's enumeration, the rhai constructors, the command
//! line's `--command` values and the documentation are built from
//! [`COMMANDS`]; `plan_detailed` calls [`CommandEntry::design`].
//!
//! Adding a command: a variant of [`CommandKind`], its design function in its
//! own file, one [`CommandEntry`] in [`COMMANDS`] and its arm in
//! [`CommandKind::entry`] (an exhaustive match: a variant without an entry
//! does not compile).

use super::error::DesignError;
use super::plan::{DesignSpec, DetailedPlan};
use super::shapers::ShaperKind;
use crate::model::Params;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The commands the planner can build.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CommandKind {
    /// Time-optimal rigid-body bang–coast–bang.
    Torb,
    /// Multistep input command.
    #[default]
    Msic,
    /// Smooth sine command (eq. 12) fitted to a many-mode MSIC (`sine_*` settings).
    Sine,
    /// Multimode zero-vibration shaper (eq. 13) convolved with TORB.
    Zvmm,
    /// Time-optimal bang–bang zero-vibration stage (eq. 14).
    ToZv,
    /// A standard shaper per coupled mode, convolved, applied to TORB.
    Shaped(ShaperKind),
    /// Robust, spill-limited stage on the sampling grid, by a cone program (`robust_*` settings).
    Robust,
    /// The fastest of the others whose worst case over `robust_h`/`robust_a` is within `robust_tol`.
    Auto,
}

/// Designs a command: the plant `p`, the design request, the plant's initial state
/// (read when `spec.replan`).
pub type DesignFn = fn(&Params, &DesignSpec, &[f64]) -> Result<DetailedPlan, DesignError>;

/// One command of the catalogue.
#[derive(Clone, Copy, Debug)]
pub struct CommandEntry {
    pub kind: CommandKind,
    /// Its name everywhere: FMU enumeration item, rhai constructor, `--command`, serde.
    pub name: &'static str,
    /// Its value in the FMU's `CommandKind` enumeration (published: never changes).
    pub value: i32,
    pub description: &'static str,
    /// The design settings that tell one design of it from another, in the order its
    /// description (rhai's `to_string`) shows them.
    pub options: &'static [&'static str],
    /// Whether it can be designed from the plant's initial state (`replan`).
    pub replans: bool,
    pub design: DesignFn,
}

/// The FMU's own item of the `CommandKind` enumeration: no design, the jib follows the input.
pub const EXTERNAL: (&str, i32, &str) =
    ("external", 3, "the input u_acc_ext, held constant over each communication step");

/// The FMU's live command driven by the input `x_target`: a re-plan from the unit's own state
/// to rest at each new target (Co-Simulation only).
pub const TARGET: (&str, i32, &str) = (
    "target",
    14,
    "re-plans from the current state to rest at the input x_target whenever it changes (Co-Simulation only)",
);

/// The FMU's live command driven by the input `v_demand`: an operator's speed demand shaped
/// sample by sample (Co-Simulation only).
pub const JOYSTICK: (&str, i32, &str) = (
    "joystick",
    15,
    "the input v_demand limited to v_max, ramped at a_max and shaped by live_shaper (Co-Simulation only)",
);

/// The FMU's own items of `CommandKind`, driven by its inputs, in the order of their values.
pub const INPUT_COMMANDS: [(&str, i32, &str); 3] = [EXTERNAL, TARGET, JOYSTICK];

use super::plan::design as d;

const SHAPER_OPTIONS: &[&str] = &["shaper_modes", "n_design"];
const EI_OPTIONS: &[&str] = &["v_tol", "shaper_modes", "n_design"];

/// Every command, TORB and MSIC first, in the order of their FMU values.
pub static COMMANDS: [CommandEntry; 13] = [
    CommandEntry {
        kind: CommandKind::Torb,
        name: "torb",
        value: 1,
        description: "time-optimal rigid-body bang-coast-bang (the unshaped reference)",
        options: &[],
        replans: false,
        design: d::torb,
    },
    CommandEntry {
        kind: CommandKind::Msic,
        name: "msic",
        value: 2,
        description: "multistep input command, 2n+3 steps designed on the linear model",
        options: &["dtau", "decel", "n_design"],
        replans: true,
        design: d::msic,
    },
    CommandEntry {
        kind: CommandKind::Sine,
        name: "sine",
        value: 4,
        description: "smooth sine command (eq. 12): sine_terms sines fitted to a 30-mode MSIC",
        options: &["sine_terms", "sine_n", "sine_dtau", "decel"],
        replans: true,
        design: d::sine,
    },
    CommandEntry {
        kind: CommandKind::Zvmm,
        name: "zvmm",
        value: 5,
        description: "multimode zero-vibration impulse sequence (eq. 13) convolved with TORB",
        options: SHAPER_OPTIONS,
        replans: false,
        design: d::zvmm,
    },
    CommandEntry {
        kind: CommandKind::ToZv,
        name: "tozv",
        value: 6,
        description: "time-optimal bang-bang zero-vibration command (eq. 14), switch times by Newton",
        options: SHAPER_OPTIONS,
        replans: false,
        design: d::to_zv,
    },
    CommandEntry {
        kind: CommandKind::Shaped(ShaperKind::Zv),
        name: "zv",
        value: 7,
        description: "ZV shaper per coupled mode (shaper_modes), convolved, applied to TORB",
        options: SHAPER_OPTIONS,
        replans: false,
        design: d::shaper,
    },
    CommandEntry {
        kind: CommandKind::Shaped(ShaperKind::Zvd),
        name: "zvd",
        value: 8,
        description: "ZVD shaper per coupled mode (shaper_modes), convolved, applied to TORB",
        options: SHAPER_OPTIONS,
        replans: false,
        design: d::shaper,
    },
    CommandEntry {
        kind: CommandKind::Shaped(ShaperKind::Zvdd),
        name: "zvdd",
        value: 9,
        description: "ZVDD shaper per coupled mode (shaper_modes), convolved, applied to TORB",
        options: SHAPER_OPTIONS,
        replans: false,
        design: d::shaper,
    },
    CommandEntry {
        kind: CommandKind::Shaped(ShaperKind::Ei),
        name: "ei",
        value: 10,
        description: "extra-insensitive shaper (v_tol) per coupled mode, convolved, applied to TORB",
        options: EI_OPTIONS,
        replans: false,
        design: d::shaper,
    },
    CommandEntry {
        kind: CommandKind::Shaped(ShaperKind::Ei2),
        name: "ei2",
        value: 11,
        description: "two-hump EI shaper (v_tol) per coupled mode, convolved, applied to TORB",
        options: EI_OPTIONS,
        replans: false,
        design: d::shaper,
    },
    CommandEntry {
        kind: CommandKind::Shaped(ShaperKind::Mzv),
        name: "mzv",
        value: 12,
        description: "modified ZV shaper per coupled mode (shaper_modes), convolved, applied to TORB",
        options: SHAPER_OPTIONS,
        replans: false,
        design: d::shaper,
    },
    CommandEntry {
        kind: CommandKind::Robust,
        name: "robust",
        value: 13,
        description: "robust spill-limited stage on the dtau_grid sampling grid: worst residual over depths h(1 +- robust_h) and cable lengths a(1 +- robust_a) minimised by a cone program",
        options: &["robust_h", "robust_a", "robust_samples", "spill_max", "t_a_target", "n_design"],
        replans: false,
        design: d::robust,
    },
    CommandEntry {
        kind: CommandKind::Auto,
        name: "auto",
        value: 16,
        description: "the fastest of the other commands whose worst residual over the robust command's sampled plants (robust_h, robust_a, robust_samples, linear model) is within robust_tol of TORB's; the choice is command_used",
        options: &["robust_h", "robust_a", "robust_samples", "robust_tol"],
        replans: false,
        design: d::auto,
    },
];

impl CommandKind {
    /// Every kind, in the catalogue's order.
    pub const ALL: [CommandKind; 13] = {
        let mut all = [CommandKind::Msic; 13];
        let mut i = 0;
        while i < 13 {
            all[i] = COMMANDS_KINDS[i];
            i += 1;
        }
        all
    };

    /// The kind's entry in [`COMMANDS`].
    pub fn entry(self) -> &'static CommandEntry {
        let at = match self {
            CommandKind::Torb => 0,
            CommandKind::Msic => 1,
            CommandKind::Sine => 2,
            CommandKind::Zvmm => 3,
            CommandKind::ToZv => 4,
            CommandKind::Shaped(ShaperKind::Zv) => 5,
            CommandKind::Shaped(ShaperKind::Zvd) => 6,
            CommandKind::Shaped(ShaperKind::Zvdd) => 7,
            CommandKind::Shaped(ShaperKind::Ei) => 8,
            CommandKind::Shaped(ShaperKind::Ei2) => 9,
            CommandKind::Shaped(ShaperKind::Mzv) => 10,
            CommandKind::Robust => 11,
            CommandKind::Auto => 12,
        };
        &COMMANDS[at]
    }

    /// The name used everywhere (`"torb"`, `"msic"`, `"tozv"`, …).
    pub fn name(self) -> &'static str {
        self.entry().name
    }

    /// The command called `name`.
    pub fn from_name(name: &str) -> Option<CommandKind> {
        COMMANDS.iter().find(|e| e.name == name).map(|e| e.kind)
    }

    /// The standard shaper this kind applies to TORB, if it is one.
    pub fn shaper(self) -> Option<ShaperKind> {
        match self {
            CommandKind::Shaped(s) => Some(s),
            _ => None,
        }
    }

    /// The names of every command, comma-separated (for messages).
    pub fn names() -> String {
        COMMANDS.iter().map(|e| e.name).collect::<Vec<_>>().join(", ")
    }
}

/// The kinds of [`COMMANDS`], for the const [`CommandKind::ALL`].
const COMMANDS_KINDS: [CommandKind; 13] = [
    CommandKind::Torb,
    CommandKind::Msic,
    CommandKind::Sine,
    CommandKind::Zvmm,
    CommandKind::ToZv,
    CommandKind::Shaped(ShaperKind::Zv),
    CommandKind::Shaped(ShaperKind::Zvd),
    CommandKind::Shaped(ShaperKind::Zvdd),
    CommandKind::Shaped(ShaperKind::Ei),
    CommandKind::Shaped(ShaperKind::Ei2),
    CommandKind::Shaped(ShaperKind::Mzv),
    CommandKind::Robust,
    CommandKind::Auto,
];

impl Serialize for CommandKind {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for CommandKind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        CommandKind::from_name(&name).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown command `{name}`, expected one of {}",
                CommandKind::names()
            ))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_its_own_entry() {
        for (i, kind) in CommandKind::ALL.into_iter().enumerate() {
            assert_eq!(kind.entry().kind, kind);
            assert_eq!(COMMANDS[i].kind, kind);
            assert_eq!(CommandKind::from_name(kind.name()), Some(kind));
        }
        let mut values: Vec<i32> =
            COMMANDS.iter().map(|e| e.value).chain(INPUT_COMMANDS.iter().map(|c| c.1)).collect();
        values.sort();
        assert_eq!(
            values,
            (1..=16).collect::<Vec<_>>(),
            "the FMU values are 1..=16, each once (auto, 16, appended)"
        );
    }

    #[test]
    fn serde_speaks_the_catalogue_names() {
        for kind in CommandKind::ALL {
            let json = serde_json::to_string(&kind).unwrap();
            assert_eq!(json, format!("\"{}\"", kind.name()));
            assert_eq!(serde_json::from_str::<CommandKind>(&json).unwrap(), kind);
        }
        let err = serde_json::from_str::<CommandKind>("\"zw\"").unwrap_err().to_string();
        assert!(err.contains("unknown command `zw`") && err.contains("robust"), "{err}");
    }
}
