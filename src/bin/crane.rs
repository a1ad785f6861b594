//! The `crane` command-line tool. Subcommands:
//!
//! - `crane run SCRIPT [--out DIR]`: runs a rhai study script; its files go below DIR.
//! - `crane design [plant and command options] [--json] [--export FILE [--cycle DT]]`: the
//!   designed command (step length, amplitudes, impulses, T, Ψ, ω_n, the residual and the
//!   robust worst case) as a table or JSON; `--export` writes it for a drive (FILE.csv: the
//!   unit's input on the drive's cycle, and FILE.json beside it; or FILE.json alone);
//!   `--plot FILE` draws the command.
//! - `crane simulate [options] [--csv FILE] [--plot FILE]`: one move, its
//!   metrics, the sampled response as CSV and the response figure (with TORB's).
//! - `crane tune [plant options] --h-range LO:HI --a-range LO:HI [--tol %] [--csv] [--plot]`:
//!   every command ranked for an uncertain level and cable length (`study::tune`).
//! - `crane fmu [--out PATH] [--platforms linux64,win64,aarch64-linux|all] [--linux64-binary PATH]
//!   [--win64-binary PATH] [--aarch64-linux-binary PATH] [--write-xml]`: packages `crane.fmu` (default
//!   `target/fmu/crane.fmu`) from the portable Linux library (default
//!   `target/x86_64-unknown-linux-gnu/release/libcrane.so`, built by tools/setup.sh
//!   without the `cli` feature for glibc 2.28) and, when built, the Windows DLL
//!   (`target/x86_64-pc-windows-gnu/release/crane.dll`, tools/build-windows.sh), and the
//!   FMI 3.0 unit `crane-fmi3.fmu` beside it with the same binaries;
//!   `--write-xml` first rewrites the committed `modelDescription/modelDescription.xml`
//!   and `modelDescription/modelDescription3.xml` from the variable table.
//!
//! Plant and command options default to the paper's Table 1 (`Params::default()`,
//! `DesignSpec::default()`).
//!
//! Built with the `package` feature alone (`--no-default-features --features package`, as
//! tools/setup.sh builds it for the first unit) it has the `fmu` subcommand only; the others
//! need the `cli` feature (a default one).

use clap::{Args, Parser, Subcommand};
#[cfg(feature = "cli")]
use crane::command::auto::Outcome;
#[cfg(feature = "cli")]
use crane::command::export::{DEFAULT_CYCLE, check_cycle};
#[cfg(feature = "cli")]
use crane::command::{CommandKind, CommandTable, DesignSpec, DriveTable, ExportFiles, Leg, PlanDetail};
#[cfg(feature = "cli")]
use crane::model::Params;
#[cfg(feature = "cli")]
use crane::registry::{self, Config, InputDrive, Interface, Kind, SETTINGS, Setting};
use crane::report::file::{replace_file, write_file};
#[cfg(feature = "cli")]
use crane::report::{Format, format_table, response_figure};
#[cfg(feature = "cli")]
use crane::script::{Host, RunOptions, run_file};
#[cfg(feature = "cli")]
use crane::sim::{RESIDUAL_DEFINITION, Tolerances, residual_amplitude};
#[cfg(feature = "cli")]
use crane::study::{SPINNER_DELAY, Spinner, bars};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "crane",
    version,
    about = "Crane with a sloshing liquid container: shaped commands and the FMI 2.0 unit"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    #[cfg(feature = "cli")]
    /// Run a rhai script (a study: tables, CSV files, plots).
    Run(RunArgs),
    #[cfg(feature = "cli")]
    /// Design a command for one move and print it.
    Design(DesignArgs),
    #[cfg(feature = "cli")]
    /// Simulate one move; print its metrics, write CSV and a plot.
    Simulate(SimulateArgs),
    #[cfg(feature = "cli")]
    /// Rank every command for an uncertain fill level and/or cable length: each designed on
    /// the ranges' midpoint, run on plants across them, sorted by T with its worst residual.
    Tune(TuneArgs),
    /// Package the FMI 2.0 co-simulation unit crane.fmu and, beside it, the FMI 3.0 one
    /// crane-fmi3.fmu.
    Fmu(FmuArgs),
}

#[cfg(feature = "cli")]
#[derive(Args)]
struct RunArgs {
    /// The script (e.g. scripts/table3.rhai).
    script: PathBuf,
    /// Directory for the files the script writes.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Run a study on its reduced grid, as the test suite does (sets `quick` in the script).
    #[arg(long)]
    quick: bool,
    /// The native work the script may do in all [s of processor time]: its simulations,
    /// designs, studies, tables and files; a call once it is used up is refused (1 to 86400).
    #[arg(long, value_name = "SECONDS", default_value_t = crane::script::sandbox::NATIVE_WORK.as_secs_f64())]
    budget: f64,
}

#[cfg(feature = "cli")]
/// The plant, the move and the command design: one option per setting of the registry that
/// the command line carries (`--h`, `--d`, `--n-modes`, `--command`, `--robust-h`, …),
/// defaults from the core's (Table 1). `--option KEY=VALUE` sets any setting by its name.
#[derive(Clone, Default)]
struct SettingArgs {
    /// The options given, in order: the setting and its text.
    given: Vec<(&'static Setting, String)>,
    options: Vec<String>,
}

#[cfg(feature = "cli")]
/// A setting's option name: its name with `-` for `_` (`v_max` → `--v-max`).
fn flag(s: &Setting) -> String {
    s.name.replace('_', "-")
}

#[cfg(feature = "cli")]
fn help(s: &Setting) -> String {
    let unit = s.unit().filter(|u| *u != crane::registry::Unit::One).map(|u| format!(" [{}]", u.name()));
    let items = match s.kind {
        Kind::Choice { of, .. } => format!(
            " ({})",
            of.items
                .iter()
                .filter(|i| i.name != registry::EXTERNAL.0)
                .map(|i| i.name)
                .collect::<Vec<_>>()
                .join(", ")
        ),
        _ => String::new(),
    };
    format!("{}{}{items}", s.description, unit.unwrap_or_default())
}

#[cfg(feature = "cli")]
impl clap::FromArgMatches for SettingArgs {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        let mut args = SettingArgs::default();
        args.update_from_arg_matches(m)?;
        Ok(args)
    }

    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        for s in SETTINGS.iter().filter(|s| s.on.cli) {
            // only what the command line gave: the defaults are the registry's already
            if m.value_source(s.name) == Some(clap::parser::ValueSource::CommandLine) {
                if let Some(v) = m.get_one::<String>(s.name) {
                    self.given.push((s, v.clone()));
                }
            }
        }
        self.options.extend(m.get_many::<String>("option").into_iter().flatten().cloned());
        Ok(())
    }
}

#[cfg(feature = "cli")]
impl Args for SettingArgs {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        let cmd = SETTINGS.iter().filter(|s| s.on.cli).fold(cmd, |cmd, s| {
            let mut arg = clap::Arg::new(s.name).long(flag(s)).value_name(s.name).help(help(s));
            arg = arg.default_value(s.default_text()).hide_default_value(false);
            if s.name == "n_modes" {
                arg = arg.visible_alias("n");
            }
            cmd.arg(arg)
        });
        cmd.arg(
            clap::Arg::new("option")
                .long("option")
                .value_name("KEY=VALUE")
                .action(clap::ArgAction::Append)
                .help("Any setting by its name, e.g. --option robust_h=0.2 (repeatable)"),
        )
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

#[cfg(feature = "cli")]
impl SettingArgs {
    /// The settings given, written into the core's types through the registry. `live`: the
    /// live commands (target, joystick) are allowed (`crane simulate` runs them).
    fn config(&self, live: bool) -> Result<Config, String> {
        let mut c = Config::default();
        let mut given = self.given.clone();
        for o in &self.options {
            let (k, v) = o
                .split_once('=')
                .ok_or_else(|| format!("--option {o:?}: give KEY=VALUE, e.g. robust_h=0.2"))?;
            let s = registry::setting(k.trim()).filter(|s| s.on.cli || s.on.script).ok_or_else(|| {
                let names: Vec<&str> =
                    SETTINGS.iter().filter(|s| s.on.cli || s.on.script).map(|s| s.name).collect();
                format!("--option: unknown setting {k:?}; the settings are {}", names.join(", "))
            })?;
            given.push((s, v.to_string()));
        }
        for (s, text) in given {
            let value = s.parse(&text).map_err(|e| e.to_string())?;
            s.write(&mut c, &value, Interface::Core).map_err(|e| e.to_string())?;
        }
        for (name, v) in initial_values(&c.run) {
            if !v.is_finite() {
                return Err(format!(
                    "--option {name}={v} is not allowed: the initial state is a finite number"
                ));
            }
        }
        match c.run.input {
            InputDrive::External => Err(format!(
                "--command external is the FMU's own (its input drives the jib); the commands are {}",
                CommandKind::names()
            )),
            InputDrive::Target | InputDrive::Joystick if !live => Err(
                "--command target and joystick change while the load moves: run them with \
                 `crane simulate --command target --x-target T:X,...` or `--command joystick --v-demand T:V,...`"
                    .into(),
            ),
            _ => Ok(c),
        }
    }
}

#[cfg(feature = "cli")]
/// The initial-state settings and their values.
fn initial_values(run: &registry::RunSettings) -> [(&'static str, f64); 3] {
    [("theta_0", run.theta_0), ("theta_dot_0", run.theta_dot_0), ("q1_0", run.q1_0)]
}

#[cfg(feature = "cli")]
/// The run options of `crane design` and `crane simulate`: the settings' equations,
/// tolerance and initial state (the FMU's `theta_0`, `theta_dot_0`, `q1_0`).
fn run_options(run: &registry::RunSettings, t_end: Option<f64>, dt_out: f64) -> RunOptions {
    RunOptions {
        t_end,
        dt_out,
        model: run.model,
        tolerances: Tolerances { rtol: run.rtol, ..Tolerances::default() },
        theta_0: run.theta_0,
        theta_dot_0: run.theta_dot_0,
        q1_0: run.q1_0,
        ..RunOptions::default()
    }
}

#[cfg(feature = "cli")]
#[derive(Args)]
struct DesignArgs {
    #[command(flatten)]
    settings: SettingArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Write the command for a drive or PLC: FILE.csv is the unit's input file (time,u_acc_ext,
    /// the mean acceleration over each cycle) with the design facts, breakpoints and impulses
    /// in FILE.json beside it; FILE.json writes the JSON only.
    #[arg(long, value_name = "FILE")]
    export: Option<PathBuf>,
    /// The drive's cycle for --export [s], 0.001 to 0.02 (default 0.001).
    #[arg(long, value_name = "DT", requires = "export", allow_negative_numbers = true)]
    cycle: Option<f64>,
    /// Draw the designed command here: its acceleration, velocity and position, and a shaper's
    /// impulses (PNG, SVG or PDF, by the extension).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

#[cfg(feature = "cli")]
#[derive(Args)]
struct TuneArgs {
    #[command(flatten)]
    settings: SettingArgs,
    /// The fill levels to hold, LO:HI [m] (absolute; the nominal plant is the midpoint).
    #[arg(long, value_name = "LO:HI")]
    h_range: Option<String>,
    /// The cable lengths to hold, LO:HI [m].
    #[arg(long, value_name = "LO:HI")]
    a_range: Option<String>,
    /// The worst residual allowed over the ranges [% of TORB's on the same plant].
    #[arg(long, default_value_t = 5.0, value_name = "PERCENT")]
    tol: f64,
    /// Write the table here: command,settings,T,worst_pct,max_delta_mm,recommended.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw each command's residual against h (and a) across and beyond the range here, with
    /// the tolerance, the range shaded and the recommended command bold (PNG, SVG or PDF).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

#[cfg(feature = "cli")]
#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    settings: SettingArgs,
    /// End of the run [s] (default: T + 2 s).
    #[arg(long)]
    t_end: Option<f64>,
    /// Output step [s].
    #[arg(long, default_value_t = 1e-3)]
    dt_out: f64,
    /// Write the sampled response here.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Draw the response here (θ, δ, x, v and u over time, with TORB's for reference): PNG,
    /// SVG or PDF, by the extension.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// `--command target`: the targets [m] and when they are given [s], `T:X,T:X,...` (the
    /// first at 0), e.g. `0:0.6,1:0.3,2:1.2`; the run ends 15 s after the last by default.
    #[arg(long, value_name = "SCHEDULE")]
    x_target: Option<String>,
    /// `--command joystick`: the speed demand [m/s], held from each time [s], `T:V,T:V,...`
    /// (the first at 0), e.g. `0:0.2,3:0`; the run ends 15 s after the last by default.
    #[arg(long, value_name = "SCHEDULE")]
    v_demand: Option<String>,
}

#[cfg(feature = "cli")]
/// A schedule `T:V,T:V,...` of `--name` as pairs (checked further by the live run).
fn schedule(name: &str, text: &str) -> Result<Vec<(f64, f64)>, String> {
    text.split(',')
        .map(|pair| {
            let parsed = pair
                .split_once(':')
                .and_then(|(t, v)| Some((t.trim().parse().ok()?, v.trim().parse().ok()?)));
            parsed.ok_or_else(|| {
                format!("--{name} {text:?}: give pairs TIME:VALUE separated by commas, e.g. 0:0.6,1:0.3")
            })
        })
        .collect()
}

#[cfg(feature = "cli")]
/// `crane simulate --command target/joystick`: the live run of the schedule given, its
/// outcome printed, the response written as any other.
fn simulate_live(args: &SimulateArgs, c: &Config) -> Result<(), String> {
    let (p, spec, run) = (&c.params, &c.spec, &c.run);
    // the live runs here start at rest (the FMU's live commands start from its initial state)
    if let Some((name, v)) = initial_values(run).into_iter().find(|(_, v)| *v != 0.0) {
        return Err(format!(
            "--option {name}={v}: crane simulate --command {} runs from rest; the initial state \
             applies to the designed commands of crane simulate and crane design, and to every \
             command of the FMU",
            spec_name(run)
        ));
    }
    if spec.replan {
        return Err(format!(
            "--option replan=true: replan applies to the designed msic and sine commands (their \
             design cancels the initial state); --command {} re-plans by itself",
            spec_name(run)
        ));
    }
    let rig = crane::sim::Rig::new(p, run.model, Tolerances { rtol: run.rtol, ..Tolerances::default() })
        .map_err(|e| e.to_string())?;
    let (flag, given) = match run.input {
        InputDrive::Target => ("x-target", &args.x_target),
        _ => ("v-demand", &args.v_demand),
    };
    let text = given
        .as_deref()
        .ok_or_else(|| format!("--command {}: give its schedule with --{flag}", spec_name(run)))?;
    let pairs = schedule(flag, text)?;
    let t_end = args.t_end.unwrap_or(pairs.last().map_or(0.0, |l| l.0) + 15.0);
    let mut spinner = Spinner::after(SPINNER_DELAY, &format!("simulating {}", spec_name(run)));
    let live = if run.input == InputDrive::Target {
        let robust = (spec.robust_h != 0.0 || spec.robust_a != 0.0).then_some(crane::command::RobustReplan {
            eps_h: spec.robust_h,
            eps_a: spec.robust_a,
            samples: spec.robust_samples,
            tol: spec.robust_tol,
        });
        let replan = crane::command::ReplanSpec {
            grid: spec.dtau_grid,
            robust,
            correction: run.replan_interval,
            spill_max: spec.spill_max,
        };
        rig.track(&replan, &pairs, t_end, args.dt_out)
    } else {
        let shaper = crane::command::LiveShaper::for_plant(p, run.live_shaper, spec.v_tol, spec.dtau_grid)
            .map_err(|e| e.to_string())?;
        rig.joystick(shaper, &pairs, t_end, args.dt_out)
    }
    .map_err(|e| e.to_string())?;
    spinner.finish();
    let r = &live.response;
    let k = r.len() - 1;
    let what = match live.arrivals.last() {
        Some(last) => format!(
            "{} re-plans, {} corrections, the last arrival at {:.3} s",
            live.replans, live.corrections, last.arrival
        ),
        None => format!("still moving at t_end: {}", live.moving),
    };
    println!(
        "{}: x_end = {:.6} m, v_end = {:.3e} m/s at t_end = {} s; {what}; residual at t_end = {:.4e} \
         (eq. 15), max|theta| = {:.3} deg",
        spec_name(run),
        r.x[k],
        r.v[k],
        r.t[k],
        r.vib_amp()[k],
        r.max_theta().to_degrees()
    );
    for (t, why) in &live.kept {
        eprintln!("crane: warning: the re-plan at t = {t} s kept the plan in force: {why}");
    }
    let title = format!("h = {} m, n = {}, {} {}", p.level, p.n_modes, flag.replace('-', "_"), text);
    let targets: Vec<f64> =
        if run.input == InputDrive::Target { pairs.iter().map(|l| l.1).collect() } else { Vec::new() };
    write_outputs(args, r, spec_name(run), &title, None, &targets)
}

#[cfg(feature = "cli")]
fn spec_name(run: &registry::RunSettings) -> &'static str {
    run.input.value().and_then(|v| registry::COMMAND_ENUM.by_value(v)).map_or("", |i| i.name)
}

#[derive(Args)]
struct FmuArgs {
    /// Where to write the FMU [default: target/fmu/crane.fmu]; the FMI 3.0 unit goes beside it
    /// (crane.fmu → crane-fmi3.fmu).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also rewrite modelDescription/modelDescription.xml (the committed copy) from the table.
    #[arg(long)]
    write_xml: bool,
    /// Platforms to carry binaries for, comma-separated: linux64, win64, aarch64-linux (in the
    /// FMI 3.0 unit only: FMI 2.0 names no folder for it), or all. Each named one must be
    /// built. [default: linux64, and win64 when target/x86_64-pc-windows-gnu/release/crane.dll
    /// is built and not older than the Linux library]
    #[arg(long)]
    platforms: Option<String>,
    /// The Linux library [default: the portable build,
    /// target/x86_64-unknown-linux-gnu/release/libcrane.so, made by tools/setup.sh].
    #[arg(long, value_name = "PATH")]
    linux64_binary: Option<PathBuf>,
    /// The Windows binary [default: target/x86_64-pc-windows-gnu/release/crane.dll].
    #[arg(long, value_name = "PATH")]
    win64_binary: Option<PathBuf>,
    /// The aarch64 Linux binary [default: target/aarch64-unknown-linux-gnu/release/libcrane.so,
    /// made by tools/build-aarch64.sh].
    #[arg(long, value_name = "PATH")]
    aarch64_linux_binary: Option<PathBuf>,
}

fn fmu(args: FmuArgs) -> Result<(), String> {
    if args.write_xml {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
        let mut written = Vec::new();
        for (file, xml, committed) in [
            (
                "modelDescription.xml",
                crane::fmi::description::generated(),
                crane::fmi::description::model_description(),
            ),
            (
                "modelDescription3.xml",
                crane::fmi::description::generated3(),
                crane::fmi::description::model_description3(),
            ),
        ] {
            if xml != committed {
                let path = dir.join(file);
                write_file(&path, xml.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))?;
                written.push(path.display().to_string());
            }
        }
        if !written.is_empty() {
            // the libraries carry the XML they were built with: they must be built again
            return Err(format!(
                "wrote {}: the variable table changed it; rebuild (bash tools/setup.sh) and package again",
                written.join(" and ")
            ));
        }
    }
    use crane::package::Platform;
    let binary = |platform: Platform| -> Result<PathBuf, String> {
        let given = match platform {
            Platform::Linux64 => args.linux64_binary.clone(),
            Platform::Win64 => args.win64_binary.clone(),
            Platform::Aarch64Linux => args.aarch64_linux_binary.clone(),
        };
        given.map_or_else(|| platform.default_binary().map_err(|e| e.to_string()), Ok)
    };
    let platforms = match &args.platforms {
        Some(list) => crane::package::parse_platforms(list).map_err(|e| e.to_string())?,
        None if args.win64_binary.is_some() => vec![Platform::Linux64, Platform::Win64],
        None => {
            let (platforms, note) = crane::package::default_platforms(&binary(Platform::Linux64)?);
            if let Some(note) = note {
                eprintln!("{note}");
            }
            platforms
        }
    };
    let binaries = platforms
        .iter()
        .map(|&platform| Ok(crane::package::Binary { platform, path: binary(platform)? }))
        .collect::<Result<Vec<_>, String>>()?;
    let out = args.out.unwrap_or_else(crane::package::default_output);
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let out3 = crane::package::fmi3_output(&out);
    type Writer = fn(&std::path::Path, &[crane::package::Binary]) -> Result<(), crane::package::PackageError>;
    for (path, write) in [(&out, crane::package::write_fmu as Writer), (&out3, crane::package::write_fmu3)] {
        // each unit whole or not at all; its errors name the unit, not the temporary file
        replace_file(
            path,
            |tmp| {
                write(tmp, &binaries).map_err(|e| {
                    e.to_string().replace(&tmp.display().to_string(), &path.display().to_string())
                })
            },
            |e| format!("{}: {e}", path.display()),
        )?;
    }
    let names: Vec<&str> = platforms.iter().map(|p| p.name()).collect();
    let fmi3_only: Vec<&str> =
        platforms.iter().filter(|p| p.fmi2_name().is_none()).map(|p| p.name()).collect();
    eprintln!("packaged binaries for {} (FMI 2.0 and FMI 3.0 units)", names.join(", "));
    if !fmi3_only.is_empty() {
        eprintln!(
            "{} in the FMI 3.0 unit only: FMI 2.0 names no platform folder for it",
            fmi3_only.join(", ")
        );
    }
    println!("{}", out.display());
    println!("{}", out3.display());
    Ok(())
}

#[cfg(feature = "cli")]
fn run(args: RunArgs) -> Result<(), String> {
    if !(1.0..=86_400.0).contains(&args.budget) {
        return Err(format!("--budget {} s: a script's budget is from 1 s to 86400 s (a day)", args.budget));
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let native_work = std::time::Duration::from_secs_f64(args.budget);
    // a script's print is not drawn over by its progress lines
    let on_print: crane::script::PrintFn = std::sync::Arc::new(|s: &str| bars().suspend(|| println!("{s}")));
    let host =
        Host { out_dir: Some(args.out.clone()), on_print: Some(on_print), progress: true, native_work };
    // a study prints and writes its results; its value is not needed here
    let mut scope = rhai::Scope::new();
    scope.push_constant("quick", args.quick);
    let _value = run_file(&args.script, &host, &mut scope).map_err(|e| e.to_string())?;
    Ok(())
}

#[cfg(feature = "cli")]
/// One move over d with the command, simulated on the nonlinear plant for Ψ and the residual.
fn outcome(
    p: &Params,
    spec: &DesignSpec,
    opts: &RunOptions,
) -> Result<crane::script::ScriptResponse, String> {
    crane::script::response::run_native(p, &[Leg::MoveTo { to: p.distance, spec: spec.clone() }], opts)
}

#[cfg(feature = "cli")]
fn design(args: DesignArgs) -> Result<(), String> {
    let Config { params: p, spec, run } = args.settings.config(false)?;
    // the file's kind and the cycle are checked before the design's work
    let files = args.export.as_deref().map(ExportFiles::for_path).transpose().map_err(|e| e.to_string())?;
    let cycle = args.cycle.map_or(Ok(DEFAULT_CYCLE), check_cycle).map_err(|e| e.to_string())?;
    args.plot.as_deref().map(Format::of).transpose().map_err(|e| e.to_string())?;
    // the initial state is the design's (replan = true) and the run's the residual is read from
    let opts = run_options(&run, None, RunOptions::default().dt_out);
    let x0 = opts.initial_state(p.n_modes);
    let mut spinner = Spinner::after(SPINNER_DELAY, &format!("designing {}", spec.command.name()));
    let plan = crane::command::plan_detailed(&p, &spec, &x0).map_err(|e| e.to_string())?;
    spinner.set_stage(&format!("simulating {} for its residual", spec.command.name()));
    let omega_n = crane::sim::Rig::new(&p, crane::model::ModelKind::Nonlinear, Tolerances::default())
        .and_then(|rig| rig.natural_frequencies())
        .map_err(|e| e.to_string())?;
    let r = outcome(&p, &spec, &opts)?;
    let residual = r.residual_percent();
    let mut table =
        CommandTable::from_plan(spec.command, &plan, &omega_n, Some(r.psi())).map_err(|e| e.to_string())?;
    if let Some(files) = &files {
        let command = &plan.plan.command;
        let drive = DriveTable::new(command, cycle).map_err(|e| e.to_string())?;
        // the table's own command on the same plant, over TORB's residual of the design's run
        let bed = crane::study::Testbed::new(&p, crane::model::ModelKind::Nonlinear, "the drive table")
            .map_err(|e| e.to_string())?;
        let replayed = bed.run(&drive.command(command.accel_end()), &x0).map_err(|e| e.to_string())?;
        spinner.finish();
        let drive_residual =
            r.last_residual().map(|(_, torb)| crane::sim::percent_of(replayed.residual, torb));
        table = table.with_drive(residual, drive.facts(drive_residual, residual));
        for (path, text) in files.contents(&table, &drive) {
            write_file(&path, text.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))?;
            eprintln!("wrote {}", path.display());
        }
        if let (Some(got), Some(want)) = (drive_residual, residual) {
            eprintln!(
                "on the {cycle} s cycle the residual is {got:.6} % of TORB's (designed {want:.6} %): the \
                 resampling costs {:+.3e} percentage points ({:+.2} % of the designed residual)",
                got - want,
                100.0 * (got - want) / want
            );
        }
    }
    spinner.finish();
    if let Some(path) = &args.plot {
        crane::report::plot::command_figure(path, &table).map_err(|e| format!("--plot: {e}"))?;
        eprintln!("wrote {}", path.display());
    }
    let f = &table.facts;
    if args.json {
        let json = serde_json::json!({
            "command": table.command,
            "dtau": f.dtau,
            "steps": f.amplitudes.len(),
            "amplitudes": f.amplitudes,
            "T": f.duration,
            "t_a": f.t_a,
            "v_f": f.v_f,
            "omega_n": f.omega_n,
            "f_n_hz": f.f_n_hz,
            "impulses": table.impulses,
            "robust_worst_percent": f.robust_worst_percent,
            "command_used": f.command_used,
            "tried": auto_tried(&plan.detail),
            "psi_mm": r.psi(),
            "residual_percent_of_torb": residual,
            "residual_definition": RESIDUAL_DEFINITION,
        });
        println!("{}", serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?);
        return Ok(());
    }
    let headers: Vec<String> = ["quantity", "value", "unit"].map(String::from).to_vec();
    // dtau as the shortest text that reads back: the step length the design used, not a rounding
    let mut rows = vec![
        vec!["command".into(), table.command.clone(), "".into()],
        vec!["command used".into(), f.command_used.clone(), "".into()],
        vec!["dtau".into(), f.dtau.to_string(), "s".into()],
        vec!["steps".into(), f.amplitudes.len().to_string(), "".into()],
        vec!["t_a".into(), format!("{:.4}", f.t_a), "s".into()],
        vec!["T".into(), format!("{:.4}", f.duration), "s".into()],
        vec!["v_f".into(), format!("{:.4}", f.v_f), "m/s".into()],
        vec!["Psi".into(), format!("{:.4}", r.psi()), "mm".into()],
        vec!["residual".into(), residual.map_or("-".into(), |v| format!("{v:.4}")), "% of TORB".into()],
    ];
    if let Some(w) = f.robust_worst_percent {
        rows.push(vec!["robust worst case".into(), format!("{w:.4}"), "% of TORB (sampled plants)".into()]);
    }
    // each mode in rad/s (what the equations use) and in Hz (what a person reads off a scope)
    for (k, (w, hz)) in f.omega_n.iter().zip(&f.f_n_hz).enumerate() {
        rows.push(vec![format!("omega_n[{}]", k + 1), format!("{w:.4}"), "rad/s".into()]);
        rows.push(vec![format!("f_n[{}]", k + 1), format!("{hz:.4}"), "Hz".into()]);
    }
    for (k, a) in f.amplitudes.iter().enumerate() {
        rows.push(vec![format!("A_{}", k + 1), format!("{a:.4}"), "m/s²".into()]);
    }
    for (k, i) in table.impulses.iter().enumerate() {
        rows.push(vec![
            format!("impulse {} at t = {:.4} s", k + 1, i.time),
            format!("{:.4}", i.amplitude),
            "".into(),
        ]);
    }
    print!("{}", format_table(&headers, &rows));
    if let PlanDetail::Auto(a) = &plan.detail {
        let headers: Vec<String> = ["candidate", "T [s]", "worst [% of TORB]", ""].map(String::from).to_vec();
        let rows: Vec<Vec<String>> = a
            .tried
            .iter()
            .map(|t| match &t.outcome {
                Outcome::Measured { duration, worst } => vec![
                    t.command.name().into(),
                    format!("{duration:.4}"),
                    format!("{worst:.4}"),
                    if t.command == a.chosen { "chosen".into() } else { "".into() },
                ],
                Outcome::Slower { duration } => {
                    vec![
                        t.command.name().into(),
                        format!("{duration:.4}"),
                        "-".into(),
                        "slower: not measured".into(),
                    ]
                }
                Outcome::Refused(why) => vec![t.command.name().into(), "-".into(), "-".into(), why.clone()],
            })
            .collect();
        println!(
            "auto: every command designed, then measured over the sampled plants (robust_h = {}, robust_a = \
             {}, {} per range, linear model) fastest first; the first within robust_tol = {} % is chosen",
            spec.robust_h,
            spec.robust_a,
            spec.robust_samples,
            100.0 * spec.robust_tol
        );
        print!("{}", format_table(&headers, &rows));
    }
    println!("residual: {RESIDUAL_DEFINITION}");
    Ok(())
}

#[cfg(feature = "cli")]
/// `auto`'s candidates for `--json`: each with its T and worst case, or why it was not designed.
fn auto_tried(detail: &PlanDetail) -> serde_json::Value {
    let PlanDetail::Auto(a) = detail else { return serde_json::Value::Null };
    a.tried
        .iter()
        .map(|t| match &t.outcome {
            Outcome::Measured { duration, worst } => {
                serde_json::json!({"command": t.command.name(), "T": duration, "worst_percent": worst})
            }
            Outcome::Slower { duration } => serde_json::json!({"command": t.command.name(), "T": duration}),
            Outcome::Refused(why) => serde_json::json!({"command": t.command.name(), "error": why}),
        })
        .collect()
}

#[cfg(feature = "cli")]
fn simulate(args: SimulateArgs) -> Result<(), String> {
    let config = args.settings.config(true)?;
    // the figure's format is checked before the run's work
    args.plot.as_deref().map(Format::of).transpose().map_err(|e| e.to_string())?;
    if matches!(config.run.input, InputDrive::Target | InputDrive::Joystick) {
        return simulate_live(&args, &config);
    }
    let Config { params: p, spec, run } = config;
    let opts = run_options(&run, args.t_end, args.dt_out);
    let mut spinner = Spinner::after(SPINNER_DELAY, &format!("simulating {}", spec.command.name()));
    let r = outcome(&p, &spec, &opts)?;
    spinner.finish();
    // Ψ is over [0, t_a]: a run that stops earlier has only its part so far
    let psi_name = if args.t_end.is_some_and(|t| t < r.t_a) { "Psi so far (to t_end)" } else { "Psi" };
    let head = format!(
        "T = {:.4} s, t_a = {:.4} s, {psi_name} = {:.4} mm, max|delta| = {:.3} mm, max|theta| = {:.3} deg",
        r.duration,
        r.t_a,
        r.psi(),
        1e3 * r.response.max_delta(),
        r.response.max_theta().to_degrees(),
    );
    match args.t_end.filter(|&t_end| t_end < r.duration) {
        Some(t_end) => {
            // the move is not over: its residual at T was never reached in this run
            eprintln!(
                "crane: warning: --t-end = {t_end} s ends before the move does (T = {:.4} s): the run \
                 stops mid-move, and its residual is that at t_end, not the move's",
                r.duration
            );
            let omega_n = crane::sim::Rig::new(&p, run.model, Tolerances::default())
                .and_then(|rig| rig.natural_frequencies())
                .map_err(|e| e.to_string())?;
            let k = r.response.len().saturating_sub(1);
            let at_end = residual_amplitude(r.response.state(k), &omega_n, p.level);
            println!(
                "{head}, residual at t_end = {at_end:.4e} at t_end = {} s (the move ends at T = {:.4} s)",
                r.response.t[k], r.duration
            );
        }
        None => {
            let (shaped, torb) = r.last_residual().unwrap_or((f64::NAN, f64::NAN));
            println!(
                "{head}, residual at T = {shaped:.4e} ({:.3} % of TORB's at its T)",
                crane::sim::percent_of(shaped, torb)
            );
        }
    }
    let title = format!("h = {} m, n = {}, d = {} m", p.level, p.n_modes, p.distance);
    // TORB's run of the same move from the same state, for the plot's reference
    let torb = match (&args.plot, r.torb_reference()) {
        (Some(_), Some(run)) => Some(run?),
        _ => None,
    };
    let reference = torb.as_ref().map(|t| ("TORB (reference)".to_string(), t.response.as_ref()));
    write_outputs(&args, &r.response, spec.command.name(), &title, reference.as_ref(), &[p.distance])
}

#[cfg(feature = "cli")]
/// `LO:HI` of `--NAME`, in metres.
fn range(name: &str, text: Option<&str>) -> Result<Option<(f64, f64)>, String> {
    let Some(text) = text else { return Ok(None) };
    let bad = || format!("--{name} {text:?}: give LO:HI in metres, e.g. 0.3:0.5");
    let (lo, hi) = text.split_once(':').ok_or_else(bad)?;
    Ok(Some((lo.trim().parse().map_err(|_| bad())?, hi.trim().parse().map_err(|_| bad())?)))
}

#[cfg(feature = "cli")]
fn tune(args: TuneArgs) -> Result<(), String> {
    let Config { params: p, spec, run } = args.settings.config(false)?;
    let tune = crane::study::TuneSpec {
        h_range: range("h-range", args.h_range.as_deref())?,
        a_range: range("a-range", args.a_range.as_deref())?,
        tol_percent: args.tol,
        model: run.model,
    };
    if tune.h_range.is_none() && tune.a_range.is_none() {
        return Err(
            "crane tune: give the uncertainty, --h-range LO:HI and/or --a-range LO:HI (metres)".into()
        );
    }
    let t = crane::study::tune(&p, &spec, &tune, crane::study::Progress::Bar).map_err(|e| e.to_string())?;
    let modes: Vec<String> = t
        .omega
        .iter()
        .enumerate()
        .map(|(k, w)| format!("mode {} band ({:.3} Hz) [%]", k + 1, w / std::f64::consts::TAU))
        .collect();
    let mut headers: Vec<String> =
        ["command", "T [s]", "worst [% of TORB]", "max |delta| [mm]"].map(String::from).to_vec();
    headers.extend(modes);
    headers.push("start values".into());
    let rows: Vec<Vec<String>> = t
        .candidates
        .iter()
        .map(|c| {
            let mut row = vec![
                format!("{}{}", c.command, if c.recommended { " *" } else { "" }),
                format!("{:.4}", c.duration),
                format!("{:.3}", c.worst_percent),
                format!("{:.3}", 1e3 * c.max_delta),
            ];
            row.extend(
                c.bands.iter().map(|b| b.map_or("-".into(), |(lo, hi)| format!("{lo:+.1} … {hi:+.1}"))),
            );
            row.push(c.settings.clone());
            row
        })
        .collect();
    let ranges = [("h", tune.h_range), ("a", tune.a_range)]
        .iter()
        .filter_map(|(n, r)| r.map(|(lo, hi)| format!("{n} from {lo} to {hi} m")))
        .collect::<Vec<_>>()
        .join(", ");
    println!(
        "{} commands designed for h = {} m, a = {} m, run on {} plants ({ranges}, {} model):",
        t.candidates.len(),
        t.nominal.level,
        t.nominal.cable,
        t.candidates.first().map_or(0, |c| c.points.len()),
        registry::Choice::item(run.model).name
    );
    print!("{}", format_table(&headers, &rows));
    println!("{}", t.verdict);
    println!(
        "residual: {RESIDUAL_DEFINITION}; a mode's band: its frequency's range within {} % (spectrum of the command over TORB's)",
        args.tol
    );
    for (name, why) in &t.refused {
        eprintln!(
            "crane: {name} not designed on the nominal plant: {}",
            crane::digits::round_long_numbers(why)
        );
    }
    if let Some(path) = &args.csv {
        let headers: Vec<String> = ["command", "settings", "T", "worst_pct", "max_delta_mm", "recommended"]
            .map(String::from)
            .to_vec();
        let rows: Vec<Vec<String>> = t
            .candidates
            .iter()
            .map(|c| {
                vec![
                    c.command.to_string(),
                    c.settings.clone(),
                    c.duration.to_string(),
                    c.worst_percent.to_string(),
                    (1e3 * c.max_delta).to_string(),
                    c.recommended.to_string(),
                ]
            })
            .collect();
        crane::report::csv::write_table(path, &headers, &rows)
            .map_err(|e| format!("--csv {}: {e}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        tune_plot(path, &t, &tune)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

#[cfg(feature = "cli")]
/// The residual of every command but TORB against each uncertain parameter, across and
/// beyond its range.
fn tune_plot(
    path: &std::path::Path,
    t: &crane::study::Tuning,
    tune: &crane::study::TuneSpec,
) -> Result<(), String> {
    use crane::report::{Panel, Series};
    use crane::study::Varied;
    let tol = tune.tol_percent;
    let mut grid = Vec::new();
    for (axis, range, unit) in [
        (Varied::Level, tune.h_range, "h: fill level [m]"),
        (Varied::Cable, tune.a_range, "a: cable length [m]"),
    ] {
        let Some(range) = range else { continue };
        let (xs, percents) =
            crane::study::tune::curves(t, axis, range, tune.model, 25, crane::study::Progress::Bar)
                .map_err(|e| e.to_string())?;
        let series = t
            .candidates
            .iter()
            .zip(&percents)
            .filter(|(c, _)| c.command != "torb")
            .map(|(c, p)| Series {
                label: if c.recommended {
                    format!("{} (recommended)", c.command)
                } else {
                    c.command.to_string()
                },
                points: xs.iter().copied().zip(p.iter().copied()).collect(),
                bold: c.recommended,
                dashed: c.worst_percent > tol,
                ..Series::default()
            })
            .collect();
        grid.push(Panel {
            title: format!("residual against {}", &unit[..1]),
            x_desc: unit.into(),
            y_desc: "residual [% of TORB's]".into(),
            series,
            hlines: vec![(format!("tolerance {tol} %"), tol)],
            y_range: Some((0.0, 6.0 * tol)),
            shade: Some((format!("the range {} to {} m", range.0, range.1), range.0, range.1)),
        });
    }
    let layout = (grid.len(), 1);
    let title = format!(
        "Commands designed for h = {} m, a = {} m (dashed: above the tolerance somewhere in the range)",
        t.nominal.level, t.nominal.cable
    );
    crane::report::panels(path, &title, &grid, layout).map_err(|e| format!("--plot: {e}"))
}

#[cfg(feature = "cli")]
/// The CSV and the response figure of `response` (with TORB's `reference` and the `targets`),
/// where asked for: each is attempted whatever became of the other, and every failure is
/// reported.
fn write_outputs(
    args: &SimulateArgs,
    response: &crane::sim::Response,
    label: &str,
    title: &str,
    reference: Option<&(String, &crane::sim::Response)>,
    targets: &[f64],
) -> Result<(), String> {
    let mut failed = Vec::new();
    if let Some(path) = &args.csv {
        match crane::report::csv::write_response(path, response) {
            Ok(()) => eprintln!("wrote {}", path.display()),
            Err(e) => failed.push(format!("--csv {}: {e}", path.display())),
        }
    }
    if let Some(path) = &args.plot {
        match response_figure(path, title, &[(label.to_string(), response)], reference, targets) {
            Ok(()) => eprintln!("wrote {}", path.display()),
            Err(e) => failed.push(format!("--plot: {e}")),
        }
    }
    if failed.is_empty() { Ok(()) } else { Err(failed.join("; ")) }
}

/// Restores the default action of SIGPIPE, which Rust's runtime ignores: a write to a closed
/// pipe (`crane design | head`) then ends the program quietly, as other command-line tools
/// end, where `println!` would panic on the EPIPE error and exit 101 (and every print of a
/// script, a table or a progress line would need its own check).
fn end_quietly_on_a_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: signal(2) with SIG_DFL installs no handler of ours, so nothing can run in a
    // signal context; it is called once, first in main, before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    end_quietly_on_a_closed_pipe();
    let cli = Cli::parse();
    let result = match cli.command {
        #[cfg(feature = "cli")]
        Command::Run(args) => run(args),
        #[cfg(feature = "cli")]
        Command::Design(args) => design(args),
        #[cfg(feature = "cli")]
        Command::Simulate(args) => simulate(args),
        #[cfg(feature = "cli")]
        Command::Tune(args) => tune(args),
        Command::Fmu(args) => fmu(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("crane: {}", crane::digits::round_long_numbers(&e));
            ExitCode::FAILURE
        }
    }
}
