//! Jib acceleration commands: TORB, the MSIC design, the rest-to-rest
//! maneuver (acceleration, cruise, deceleration) and the planner over them;
//! the paper's comparison commands (smooth sine fit, ZVMM, TO ZV bang–bang,
//! eqs. 12–14), the standard input shapers, with the impulse sequences
//! and convolution they share, and the robust spill-limited command designed
//! by a cone program; the re-plan from any state to a target (a linear
//! program per length) and an operator's speed demand shaped live; a designed command exported as a table for a drive.

pub mod auto;
pub mod bang_bang;
pub mod bounds;
pub mod catalog;
pub mod error;
pub mod export;
pub mod impulses;
pub mod joystick;
pub mod legs;
pub mod maneuver;
pub mod msic;
pub mod newton;
pub mod plan;
pub mod profile;
pub mod replan;
pub mod robust;
pub mod shapers;
pub mod sine;
pub mod torb;
pub mod zvmm;

pub use auto::{AutoDesign, AutoError, Tried};
pub use bang_bang::{
    BangBang, NewtonStats, ToZv, ToZvError, bang_bang_rest_to_rest, to_zv, to_zv_any_distance,
};
pub use bounds::{
    MAX_DESIGN_BYTES, MAX_DESIGN_SECONDS, MAX_MOVE_SECONDS, MAX_TOZV_MODES, MAX_TOZV_WORK, MAX_ZVMM_MODES,
    Work,
};
pub use catalog::{COMMANDS, CommandEntry, CommandKind};
pub use error::{DesignError, WorkRefusal};
pub use export::{
    Breakpoint, CommandTable, DesignFacts, DriveFacts, DriveTable, ExportError, ExportFiles, Impulse,
};
pub use impulses::{Impulses, MAX_IMPULSES, Mode};
pub use joystick::{LiveShaper, LiveShaperState, MAX_HISTORY};
pub use legs::{Leg, LegReport, MAX_LEGS, Schedule, check_leg_count, plan_legs};
pub use maneuver::{Decel, StepStage, rest_to_rest, rest_to_rest_with, step_distance};
pub use msic::{Limits, MAX_SCAN_POINTS, MsicDesigner};
pub use newton::NewtonError;
pub use plan::{DesignSpec, DetailedPlan, Plan, PlanDetail, plan, plan_detailed, project_state};
pub use profile::{Command, Segment, Shape, Sine, linear_end_state, linear_state_at};
pub use replan::{
    DEFAULT_CORRECTION, LIMIT_MARGIN, MAX_CORRECTION, MAX_REPLAN_STEPS, Replan, ReplanError, ReplanSpec,
    RobustReplan, StartState, TargetTracker, correction, feasible, next_correction, replan, replan_with,
};
pub use robust::{MAX_ROBUST_SAMPLES, RobustDesign, RobustError, RobustSpec, SampleResidual, robust};
pub use shapers::{ShaperKind, multi_mode_shaper, shaped_torb, shaper};
pub use sine::{MAX_SINE_TERMS, SineFit, SineFitError, fit_sines, sine_rest_to_rest, speed_limited};
pub use torb::{torb, torb_stage, torb_stage_for, torb_velocity};
pub use zvmm::{Zvmm, ZvmmError, zvmm};
