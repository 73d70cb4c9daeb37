//! Command-line arguments.

use clap::{Args, Parser, Subcommand, ValueEnum};

/// Kinematics, singularity analysis and IK selection for UR/TM-type 6-DOF arms.
///
/// Units: metres, radians, seconds everywhere (the paper's experiment also shows det J in mm^3).
#[derive(Debug, Parser)]
#[command(name = "urkin", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the robot presets with their DH parameters and joint limits.
    Robots(RobotsArgs),
    /// Forward kinematics of a joint vector: pose, det J and singularity report.
    Fk(FkArgs),
    /// Inverse kinematics of a pose: all eight slots and the selected solution.
    Ik(IkArgs),
    /// The paper's ten-pose experiment (docs/kinematics.md, section 8), ur5-paper, q_prev = 0.
    Paper(PaperArgs),
    /// Plan a path file into a timed joint trajectory, report it, and optionally export it.
    Plan(PlanArgs),
    /// Run an experiment's workspace sweeps and path statistics into Parquet files and summaries.
    Sweep(SweepArgs),
    /// Join the shards of a sharded sweep (all `run.shard-K-of-N.json` in a directory).
    Merge(MergeArgs),
    /// Build the report (plots, tables, index.md/html, manifest.json) of a report set; with no
    /// set, the built-in default set, written to reports/default/.
    Report(ReportArgs),
    /// How far a calibrated arm's model file is from its nominal preset: per joint, and at the
    /// TCP over a seeded sample of the joint space.
    Calibration(CalibrationArgs),
}

#[derive(Debug, Args)]
pub struct CalibrationArgs {
    /// The calibrated model file (ur_calibration's kinematics YAML, or a TOML model with a
    /// `[calibration]` table).
    pub file: String,
    /// The nominal preset to compare with; by default the preset nearest the file's DH table.
    #[arg(long)]
    pub against: Option<String>,
    /// Joint configurations sampled.
    #[arg(long, default_value_t = 2000)]
    pub samples: usize,
    /// Seed of the sample.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Options every command has.
#[derive(Debug, Args)]
pub struct OutputArgs {
    /// Print JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct RobotArgs {
    /// A preset name (see `urkin robots`) or the path of a model file (.toml, or UR's
    /// default_kinematics.yaml).
    #[arg(long, default_value = "ur5e")]
    pub robot: String,
    /// Flange-to-TCP transform as UR's `p[x,y,z,rx,ry,rz]` (m, rotation vector in rad); replaces
    /// the model file's tool.
    #[arg(long, value_name = "X,Y,Z,RX,RY,RZ", allow_hyphen_values = true)]
    pub tool: Option<String>,
    /// Validity thresholds and angle convention: `default` (continuous windings) or `paper`
    /// (wrap into [-pi, pi] and snap, the paper's thresholds).
    #[arg(long, value_enum, default_value_t = Profile::Default)]
    pub profile: Profile,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Profile {
    Default,
    Paper,
}

#[derive(Debug, Args)]
pub struct RobotsArgs {
    /// Model files to list after the presets (with their geometry and calibration identifier).
    pub files: Vec<String>,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, Args)]
pub struct FkArgs {
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Joint angles q1..q6 in radians, comma separated.
    #[arg(long, value_name = "Q1,..,Q6", allow_hyphen_values = true)]
    pub joints: String,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Select {
    /// Both algorithms' choices.
    All,
    /// Algorithm 1: all solutions, least joint motion.
    Alg1,
    /// Algorithm 2: the finite state machine.
    Alg2,
}

#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("target").required(true).args(["pose", "matrix"])))]
pub struct IkArgs {
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Target TCP pose as UR's `p[x,y,z,rx,ry,rz]`: metres and a rotation vector (rad).
    #[arg(long, value_name = "X,Y,Z,RX,RY,RZ", allow_hyphen_values = true)]
    pub pose: Option<String>,
    /// Target TCP pose as a 4x4 homogeneous matrix, 16 numbers row by row.
    #[arg(long, value_name = "M11,..,M44", allow_hyphen_values = true)]
    pub matrix: Option<String>,
    /// Which selection to show.
    #[arg(long, value_enum, default_value_t = Select::All)]
    pub select: Select,
    /// Previous joint configuration for the selection (rad).
    #[arg(
        long,
        value_name = "Q1,..,Q6",
        allow_hyphen_values = true,
        default_value = "0,0,0,0,0,0"
    )]
    pub prev: String,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, Args)]
pub struct PaperArgs {
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StrategyArg {
    Alg1,
    Alg2,
    Optimal,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    Csv,
    Parquet,
    Mcap,
    Urscript,
}

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The path file (TOML).
    pub path: std::path::PathBuf,
    /// Write the trajectory here; the format follows the extension (.csv, .parquet, .mcap,
    /// .script) unless --format says otherwise. Without it, only the report is printed.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Export format, overriding the extension.
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// IK selection strategy, overriding the path file's.
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyArg>,
    /// Plan despite jumps: report them as warnings instead of refusing.
    #[arg(long)]
    pub allow_jumps: bool,
    /// Controller rate of the output (Hz), overriding the path file and the robot's default
    /// (500 Hz e-Series, UR20, UR30, Techman and AUBO; 125 Hz CB3).
    #[arg(long)]
    pub rate: Option<f64>,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The experiment file (TOML).
    pub experiment: std::path::PathBuf,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: std::path::PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Compute only shard K of N (contiguous sample ranges), e.g. `--shard 3/16`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The directory the shards wrote into.
    pub dir: std::path::PathBuf,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The report set file (TOML; experiment and path files relative to it). Default: the
    /// built-in set (experiments/default.toml, embedded).
    pub set: Option<std::path::PathBuf>,
    /// Report directory, replaced atomically (default: reports/<set name>).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Build from stored results in DIR/<experiment name>/ (e.g. reports/default/data) instead
    /// of running the experiments.
    #[arg(long, value_name = "DIR")]
    pub from: Option<std::path::PathBuf>,
    /// Worker threads for the sweeps (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub output: OutputArgs,
}
