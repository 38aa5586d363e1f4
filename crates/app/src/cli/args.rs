//! The command line of `segment`, as clap types.
//!
//! Every field of [`decompose::Params`] is an option here, with the library's default read
//! from `Params::default()` when `--help` is printed, so a re-tuned default shows up without
//! touching this file; [`DecomposeArgs::params`] maps the options back onto the struct, and
//! [`DecomposeArgs::checked_params`] reports a value out of range by the option's name.

use std::path::PathBuf;

use crate::render::UpAxis;
use anyhow::anyhow;
use clap::parser::ValueSource;
use clap::{ArgMatches, Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use decompose::{BoundaryMode, Detail, DistancePath, GeodesicMode, Parameter, Params};

/// `segment`: decompose 3D meshes into meaningful parts (Katz & Tal 2003), evaluate
/// segmentations against the Princeton benchmark, and describe meshes.
#[derive(Debug, Parser)]
#[command(
    name = "segment",
    version,
    about = "Decompose 3D meshes into meaningful parts (hierarchical fuzzy decomposition)",
    long_about = "Decompose 3D meshes into meaningful parts (Katz & Tal 2003 hierarchical fuzzy \
decomposition).\n\nWith mesh files as arguments, writes for each NAME into OUT (default: NAME.meshseg/ \
beside the input): NAME.seg (one label per input face), NAME.colored.ply, parts/NAME.partK.obj, \
NAME.json and, with --png, NAME.png.\n\nSubcommands `eval` and `info` score segmentations and \
describe meshes; `edit` corrects a segmentation by hand (split a patch between two faces along \
its crease, merge patches, paint faces into a patch and snap the result onto the nearby crease), \
as the window's Correct tools do.",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
pub struct Cli {
    /// `eval`, `info` or `edit`; none means: decompose the given meshes.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// What to decompose and how.
    #[command(flatten)]
    pub segment: SegmentArgs,
}

impl Cli {
    /// Parses the process's arguments as [`Parser::parse`] does (exiting on a usage error),
    /// and keeps the matches too: messages quote a value as it was typed, which a float's
    /// own digits may not be (`0.49999999999` is 0.5 as an `f32`).
    pub fn parse_with_matches() -> (Cli, ArgMatches) {
        let matches = Cli::command().get_matches();
        match Cli::from_arg_matches(&matches) {
            Ok(cli) => (cli, matches),
            Err(e) => e.format(&mut Cli::command()).exit(),
        }
    }
}

/// The subcommands beside the default (decompose).
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Score candidate segmentations against reference ones with the Princeton Segmentation
    /// Benchmark's metrics (Rand Index error, Hamming Rm/Rf/HD, GCE, LCE, Cut Discrepancy).
    Eval(EvalArgs),
    /// Counts, genus, boundary loops, components, bounding box and the repairs the mesh
    /// builder made.
    Info(InfoArgs),
    /// Correct a segmentation by hand: split a patch between two faces, merge patches, or
    /// paint faces into a patch (and snap), writing a new .seg.
    #[command(about = EDIT_ABOUT, long_about = EDIT_LONG_ABOUT)]
    Edit(EditArgs),
}

/// Options of the default command: decompose meshes.
#[derive(Debug, Args)]
pub struct SegmentArgs {
    /// Mesh files (.obj, .off, .ply, .stl). Processed in sorted order.
    #[arg(value_name = "MESH", required = true)]
    pub meshes: Vec<PathBuf>,
    /// Output folder; several inputs share it (their file names differ by NAME). Default: a
    /// folder NAME.meshseg/ beside each input.
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Files decomposed at once; the cores are shared out among them for their own
    /// parallel kernels. Default: the number of cores.
    #[arg(long, short, value_name = "N")]
    pub jobs: Option<usize>,
    /// Take only share I of N of the sorted inputs (inputs I, I+N, I+2N, … counting from
    /// 0), for a job array: e.g. `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Also render NAME.png headless (needs a GPU adapter; lavapipe will do).
    #[arg(long)]
    pub png: bool,
    /// Size of the PNG in pixels.
    #[arg(long, value_name = "WxH", default_value = "800x600", value_parser = parse_size)]
    pub size: ImageSize,
    /// Camera of the PNG.
    #[command(flatten)]
    pub view: View,
    /// No progress bars, no per-file lines on stderr (errors and warnings still print).
    #[arg(long, short)]
    pub quiet: bool,
    /// Print the run's summary as JSON on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// One line per input on stdout, without the tree of why each patch was split or left
    /// whole.
    #[arg(long)]
    pub brief: bool,
    /// The decomposition's parameters.
    #[command(flatten)]
    pub decompose: DecomposeArgs,
    /// Merging of vertices at the same place when the file is read: `auto` merges
    /// bit-identical positions where that joins pieces the file left apart (a triangle
    /// soup), `exact` always merges them, `off` keeps every vertex, and a number merges
    /// vertices within that fraction of the bounding box's diagonal (e.g. 1e-6).
    #[arg(long, value_name = "off|exact|auto|TOL", default_value = "auto", value_parser = parse_weld)]
    pub weld: halfedge::Weld,
}

/// One option per field of [`decompose::Params`]: its long name and help are the field's
/// entry in the parameter table ([`decompose::PARAMETERS`]), its default `Params::default()`.
#[derive(Debug, Args)]
#[command(next_help_heading = "Decomposition parameters")]
pub struct DecomposeArgs {
    /// `k`.
    #[arg(long, short, value_name = "N", conflicts_with = "auto", help = Parameter::K.help())]
    pub k: Option<usize>,
    /// Decompose automatically (the default): binary splits, each kept when its cut is
    /// salient enough for --detail.
    #[arg(long)]
    pub auto: bool,
    /// `target_segments`.
    #[arg(long, short = 's', value_name = "M", help = Parameter::TARGET_SEGMENTS.help())]
    pub segments: Option<usize>,
    /// `max_depth`.
    #[arg(long, short = 'l', value_name = "L", default_value_t = Params::default().max_depth,
          help = Parameter::MAX_DEPTH.help())]
    pub levels: usize,
    /// `epsilon`.
    #[arg(long, value_name = "E", default_value_t = Params::default().epsilon,
          help = Parameter::EPSILON.help())]
    pub epsilon: f32,
    /// `delta`.
    #[arg(long, value_name = "D", default_value_t = Params::default().delta,
          help = Parameter::DELTA.help())]
    pub delta: f32,
    /// `eta_convex`.
    #[arg(long, value_name = "H", default_value_t = Params::default().eta_convex,
          help = Parameter::ETA_CONVEX.help())]
    pub eta_convex: f32,
    /// `geodesic`.
    #[arg(long, value_parser = named::<GeodesicMode>(&GeodesicMode::NAMES),
          default_value = Params::default().geodesic.name(), help = Parameter::GEODESIC.help())]
    pub geodesic: GeodesicMode,
    /// `boundary`.
    #[arg(long, value_parser = named::<BoundaryMode>(&BoundaryMode::NAMES),
          default_value = Params::default().boundary.name(), help = Parameter::BOUNDARY.help())]
    pub boundary: BoundaryMode,
    /// `distance_path`.
    #[arg(long, value_parser = named::<DistancePath>(&DistancePath::NAMES),
          default_value = Params::default().distance_path.name(),
          help = Parameter::DISTANCE_PATH.help())]
    pub apsp: DistancePath,
    /// `max_iterations`.
    #[arg(long, value_name = "N", default_value_t = Params::default().max_iterations,
          help = Parameter::MAX_ITERATIONS.help())]
    pub max_iterations: usize,
    /// `min_island`.
    #[arg(long, value_name = "FACES", default_value_t = Params::default().min_island,
          help = Parameter::MIN_ISLAND.help())]
    pub min_island: usize,
    /// `detail`.
    #[arg(long, value_name = "LEVEL", default_value_t = Params::default().detail,
          value_parser = parse_detail, help = Parameter::DETAIL.help())]
    pub detail: Detail,
    /// `join_gap`.
    #[arg(long, value_name = "FRACTION", default_value_t = Params::default().join_gap,
          help = Parameter::JOIN_GAP.help())]
    pub join_gap: f32,
    /// `min_faces`.
    #[arg(long, value_name = "FACES", default_value_t = Params::default().min_faces,
          help = Parameter::MIN_FACES.help())]
    pub min_faces: usize,
    /// `exact_max_faces`.
    #[arg(long, value_name = "FACES", default_value_t = Params::default().exact_max_faces,
          help = Parameter::EXACT_MAX_FACES.help())]
    pub exact_max_faces: usize,
    /// `memory_budget`.
    #[arg(long, value_name = "BYTES", default_value_t = Params::default().memory_budget,
          value_parser = parse_bytes,
          help = format!("{} Bytes, or with a K/M/G/T suffix (powers of 1024).",
                         Parameter::MEMORY_BUDGET.help()))]
    pub memory_budget: u64,
    /// `samples`.
    #[arg(long, value_name = "N", default_value_t = Params::default().samples,
          help = Parameter::SAMPLES.help())]
    pub samples: usize,
    /// `pair_candidates`.
    #[arg(long, value_name = "N", default_value_t = Params::default().pair_candidates,
          help = Parameter::PAIR_CANDIDATES.help())]
    pub pair_candidates: usize,
    /// `candidate_epsilon`.
    #[arg(long, value_name = "E", default_value_t = Params::default().candidate_epsilon,
          help = Parameter::CANDIDATE_EPSILON.help())]
    pub candidate_epsilon: f32,
    /// `proxy_faces`.
    #[arg(long, value_name = "N|off", default_value_t = ProxyFacesArg(Params::default().proxy_faces),
          value_parser = parse_proxy_faces, help = Parameter::PROXY_FACES.help())]
    pub proxy_faces: ProxyFacesArg,
    /// `speck_area`.
    #[arg(long, value_name = "FRACTION", default_value_t = Params::default().speck_area,
          help = Parameter::SPECK_AREA.help())]
    pub speck_area: f32,
    /// `thickness_weight`.
    #[arg(long, value_name = "TAU", default_value_t = Params::default().thickness_weight,
          help = Parameter::THICKNESS_WEIGHT.help())]
    pub thickness_weight: f32,
}

/// A value parser for an enum of the library by its command-line `names` (which `--help`
/// lists as the possible values), read by the enum's own `FromStr`.
fn named<T>(names: &'static [&'static str]) -> impl clap::builder::TypedValueParser<Value = T>
where
    T: std::str::FromStr<Err = decompose::Error> + Clone + Send + Sync + 'static,
{
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(names).try_map(|name: String| name.parse::<T>())
}

impl DecomposeArgs {
    /// The parameters these options stand for. Fields without an option keep
    /// `Params::default()`; none is left out today, and the exhaustive struct literal makes
    /// the compiler say so when a field is added to `Params`.
    pub fn params(&self) -> Params {
        let defaults = Params::default();
        Params {
            eta_convex: self.eta_convex,
            delta: self.delta,
            geodesic: self.geodesic,
            epsilon: self.epsilon,
            // `--auto` only documents the default; clap makes it exclude `--k`.
            k: if self.auto {
                None
            } else {
                self.k.or(defaults.k)
            },
            max_iterations: self.max_iterations,
            boundary: self.boundary,
            min_island: self.min_island,
            detail: self.detail,
            join_gap: self.join_gap,
            min_faces: self.min_faces,
            max_depth: self.levels,
            target_segments: self.segments.or(defaults.target_segments),
            distance_path: self.apsp,
            exact_max_faces: self.exact_max_faces,
            memory_budget: self.memory_budget,
            samples: self.samples,
            pair_candidates: self.pair_candidates,
            candidate_epsilon: self.candidate_epsilon,
            proxy_faces: self.proxy_faces.0,
            speck_area: self.speck_area,
            thickness_weight: self.thickness_weight,
        }
    }

    /// [`Self::params`], checked by [`Params::validate`]. A value out of range is reported
    /// by its option and the text typed for it in `matches` (the command line these options
    /// were parsed from), e.g. `--levels 0 is invalid: must be at least 1`, rather than by
    /// the library's field name.
    pub fn checked_params(&self, matches: &ArgMatches) -> anyhow::Result<Params> {
        let params = self.params();
        match params.validate() {
            Ok(()) => Ok(params),
            Err(decompose::Error::Params(decompose::ParamError::InvalidParameter {
                name,
                value,
                reason,
            })) => Err(anyhow!(invalid_option(name, &value, &reason, matches))),
            Err(e) => Err(anyhow::Error::new(e).context("bad parameter")),
        }
    }
}

/// `--option VALUE is invalid: REASON`, quoting the value as typed. A float's value after
/// rounding to `f32` (`value`, the library's) is added where it differs from the typed one,
/// since the rounding can be what pushed it out of range.
fn invalid_option(field: &str, value: &str, reason: &str, matches: &ArgMatches) -> String {
    let command = Cli::command();
    let Some((id, long)) = Parameter::named(field).and_then(|p| {
        command
            .get_arguments()
            .find(|a| a.get_long() == Some(p.option))
            .map(|a| (a.get_id().as_str(), p.option))
    }) else {
        return format!("parameter `{field}` = {value} is invalid: {reason}");
    };
    let typed = matches
        .value_source(id)
        .filter(|s| *s == ValueSource::CommandLine)
        .and_then(|_| matches.get_raw(id))
        .and_then(|mut raw| raw.next_back())
        .map(|raw| raw.to_string_lossy().into_owned());
    let Some(typed) = typed else {
        return format!("--{long} {value} is invalid: {reason}");
    };
    let as_number = |t: &str| t.trim().parse::<f64>().ok();
    match (as_number(&typed), as_number(value)) {
        (Some(t), Some(v)) if t != v && !(t.is_nan() && v.is_nan()) => {
            format!("--{long} {typed} is invalid: {reason} (as a 32-bit float it is {value})")
        }
        _ => format!("--{long} {typed} is invalid: {reason}"),
    }
}

/// Options of `segment eval`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  segment eval 341.off 341.meshseg/341.seg seg/341/341_*.seg\n  segment eval --dir psb-dev --seg-dir results/"
)]
pub struct EvalArgs {
    /// The mesh, then the candidate .seg, then one or more reference .seg files.
    #[arg(value_name = "MESH CANDIDATE REFERENCE", num_args = 3.., required_unless_present = "dir", conflicts_with = "dir")]
    pub files: Vec<PathBuf>,
    /// A benchmark folder laid out as off/<id>.off and seg/<id>/<id>_<n>.seg: every model
    /// with a candidate is scored against all its human segmentations.
    #[arg(long, value_name = "PSB_ROOT")]
    pub dir: Option<PathBuf>,
    /// Where the candidates <id>.seg are. Default: the folders `segment` writes,
    /// PSB_ROOT/off/<id>.meshseg/<id>.seg.
    #[arg(long, value_name = "DIR", requires = "dir")]
    pub seg_dir: Option<PathBuf>,
    /// JSON on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Options of `segment info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Mesh files.
    #[arg(value_name = "MESH", required = true)]
    pub meshes: Vec<PathBuf>,
    /// JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Pieces closer than this fraction of the bounding box's diagonal count as one object
    /// (as `segment --join-gap` decomposes them).
    #[arg(long, value_name = "FRACTION", default_value_t = Params::default().join_gap)]
    pub join_gap: f32,
    /// Merging of vertices at the same place when the file is read: `auto` merges
    /// bit-identical positions where that joins pieces the file left apart (a triangle
    /// soup), `exact` always merges them, `off` keeps every vertex, and a number merges
    /// vertices within that fraction of the bounding box's diagonal (e.g. 1e-6).
    #[arg(long, value_name = "off|exact|auto|TOL", default_value = "auto", value_parser = parse_weld)]
    pub weld: halfedge::Weld,
}

/// `segment edit`'s line in `segment --help`.
const EDIT_ABOUT: &str = "Correct a segmentation by hand: split a patch between two faces, merge \
patches, or paint faces into a patch (and snap), writing a new .seg";

/// `segment edit --help`'s description.
const EDIT_LONG_ABOUT: &str = "Correct a segmentation by hand, one operation a run, and write \
the result to a new .seg (never over MESH or LABELS.seg; written to a temporary file and renamed, so it is complete or \
absent).\n\nFace numbers are those of MESH as its file lists them (its polygons, the lines of \
LABELS.seg, counted from 0); labels are those LABELS.seg holds. The new file labels every face of \
MESH, renumbered 0..m in order of first appearance as every .seg that segment writes; stdout says \
which label the edited patch has in it.\n\nCuts use the decomposition's min-cut capacities with \
its default parameters, so a split or a snap follows the concave creases an automatic cut does.";

/// Options of `segment edit`: one correction of a segmentation, written to a new `.seg`.
#[derive(Debug, Args)]
#[command(
    after_help = "FACES (for --paint): face numbers and inclusive ranges separated by commas, e.g. \
`10,11,12` or `10-20,35`. --paint-file FILE reads the same from a file, separated by commas, \
spaces or new lines (`#` starts a comment), for lists too long for a command line.\n\n\
Exit status: 0 written; 1 an input could not be read or does not fit the operation (a face out \
of range, two faces of different patches, a label no face has, --out naming an input); 2 a bad \
command line.\n\nExamples:\n  segment edit dumbbell.obj dumbbell.seg --merge 0 1 2 --out whole.seg\n  \
segment edit dumbbell.obj whole.seg --split 12 4100 --out split.seg\n  \
segment edit dumbbell.obj dumbbell.seg --paint 10-40,77 --label 2 --snap 4 --out painted.seg"
)]
#[command(group(
    clap::ArgGroup::new("operation")
        .required(true)
        .multiple(true)
        .args(["split", "merge", "paint", "paint_file", "snap"])
))]
#[command(group(clap::ArgGroup::new("painting").args(["paint", "paint_file"])))]
pub struct EditArgs {
    /// The mesh the segmentation is of (.obj, .off, .ply, .stl).
    #[arg(value_name = "MESH")]
    pub mesh: PathBuf,
    /// The segmentation: one label per face of MESH, one a line (the benchmark's .seg).
    #[arg(value_name = "LABELS.seg")]
    pub labels: PathBuf,
    /// Split the patch of face A in two by its cheapest cut between faces A and B (along
    /// its concave crease): A's side keeps its label, B's side becomes a new patch. Both
    /// faces must be in one patch.
    #[arg(long, num_args = 2, value_names = ["A", "B"],
          conflicts_with_all = ["merge", "paint", "paint_file", "snap"])]
    pub split: Option<Vec<u32>>,
    /// Merge patches: every face of Q (and of any further label given) takes label P.
    #[arg(long, num_args = 2.., value_names = ["P", "Q"],
          conflicts_with_all = ["paint", "paint_file", "snap"])]
    pub merge: Option<Vec<u32>>,
    /// Paint these faces into the patch of --label (see FACES below).
    #[arg(long, value_name = "FACES", value_parser = parse_face_list,
          conflicts_with = "paint_file", requires = "label")]
    pub paint: Option<FaceList>,
    /// Paint the faces listed in FILE into the patch of --label.
    #[arg(long, value_name = "FILE", requires = "label")]
    pub paint_file: Option<PathBuf>,
    /// The label the painted faces take; a patch of LABELS.seg.
    #[arg(long, value_name = "P", requires = "painting")]
    pub label: Option<u32>,
    /// After a paint: move the boundaries within RINGS rings of faces of the painted ones
    /// onto the cheapest cut in that band, so that a rough paint ends on the crease nearby.
    /// Alone: every boundary of LABELS.seg. [1, 64]
    #[arg(long, value_name = "RINGS", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub snap: Option<u32>,
    /// Where to write the new segmentation (its folder must exist; never MESH or LABELS.seg).
    #[arg(long, short, value_name = "NEW.seg")]
    pub out: PathBuf,
    /// Print what was done as JSON on stdout instead of a line.
    #[arg(long)]
    pub json: bool,
}

/// A list of face numbers, as `--paint` takes it (see [`parse_face_list`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FaceList(pub Vec<u32>);

/// Parses `--weld`.
fn parse_weld(s: &str) -> Result<halfedge::Weld, String> {
    s.parse()
}

/// Face numbers and inclusive ranges separated by commas (`10,11,12`, `10-20,35`); in a
/// file also by white space and new lines, with `#` starting a comment. Repeats are
/// allowed; a range must not run backwards or hold more than 100,000,000 faces.
pub fn parse_face_list(text: &str) -> Result<FaceList, String> {
    let mut faces = Vec::new();
    for line in text.lines() {
        let line = line.split_once('#').map_or(line, |(kept, _)| kept);
        for item in line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
        {
            let number = |t: &str| {
                t.parse::<u32>()
                    .map_err(|_| format!("`{item}` is not a face number or a range A-B"))
            };
            match item.split_once('-') {
                Some((a, b)) => {
                    let (a, b) = (number(a)?, number(b)?);
                    if b < a {
                        return Err(format!("range `{item}` runs backwards"));
                    }
                    if b - a >= 100_000_000 {
                        return Err(format!("range `{item}` holds too many faces"));
                    }
                    faces.extend(a..=b);
                }
                None => faces.push(number(item)?),
            }
        }
    }
    if faces.is_empty() {
        return Err("no face numbers given".to_string());
    }
    Ok(FaceList(faces))
}

/// `--shard I/N`: share `index` of `count`, `index < count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which share, from 0.
    pub index: usize,
    /// How many shares.
    pub count: usize,
}

impl Shard {
    /// Whether the input at `position` of the sorted list belongs to this share. Round
    /// robin rather than contiguous blocks: sorted benchmark ids of similar size then
    /// spread over the shares.
    pub fn takes(&self, position: usize) -> bool {
        position % self.count == self.index
    }
}

fn parse_shard(text: &str) -> Result<Shard, String> {
    let (i, n) = text
        .split_once('/')
        .ok_or_else(|| format!("`{text}` is not I/N (e.g. 0/4)"))?;
    let index: usize = i
        .trim()
        .parse()
        .map_err(|_| format!("`{i}` is not a share number"))?;
    let count: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("`{n}` is not a share count"))?;
    if count == 0 || index >= count {
        return Err(format!("share {index} of {count}: need 0 ≤ I < N"));
    }
    Ok(Shard { index, count })
}

/// `--size WxH`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageSize {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
}

fn parse_size(text: &str) -> Result<ImageSize, String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}` is not WxH (e.g. 800x600)"))?;
    let parse = |s: &str| -> Result<u32, String> {
        match s.trim().parse::<u32>() {
            Ok(v) if (1..=16384).contains(&v) => Ok(v),
            _ => Err(format!("`{s}` is not a size in 1..=16384 pixels")),
        }
    };
    Ok(ImageSize {
        width: parse(w)?,
        height: parse(h)?,
    })
}

/// The PNG's camera: `--view AZ,EL` and `--up x|y|z`.
#[derive(Clone, Copy, Debug, PartialEq, clap::Args)]
pub struct View {
    /// Camera of the PNG: azimuth about the up axis and elevation, in degrees.
    #[arg(long = "view", value_name = "AZ,EL", default_value = "30,25", value_parser = parse_view, allow_hyphen_values = true)]
    pub angles: Angles,
    /// The mesh's up axis in the PNG: x, y or z; guessed from its shape when not given (+Y or
    /// +Z, whichever stands it on more of its footprint, as feet or a base do; where neither
    /// does, +Z for a shape narrowest in y, as scans stored Z-up are).
    #[arg(long, value_name = "AXIS", value_parser = parse_up)]
    pub up: Option<UpAxis>,
}

/// `--view AZ,EL`, in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Angles {
    /// Azimuth about the up axis, degrees.
    pub azimuth: f32,
    /// Elevation above the horizontal, degrees.
    pub elevation: f32,
}

fn parse_up(text: &str) -> Result<UpAxis, String> {
    text.parse()
}

fn parse_view(text: &str) -> Result<Angles, String> {
    let (a, e) = text
        .split_once(',')
        .ok_or_else(|| format!("`{text}` is not AZ,EL in degrees (e.g. 30,25)"))?;
    // Checked in f64 on the typed text, so the message and the bound agree: an elevation
    // that rounds to ±90° as an f32 is inside the interval and is kept off the pole by the
    // camera's own clamp when the PNG is rendered.
    let parse = |s: &str| -> Result<f64, String> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{s}` is not an angle in degrees"))
    };
    let elevation = parse(e)?;
    if elevation.abs() >= 90.0 {
        return Err(format!("elevation {}° is not in (-90°, 90°)", e.trim()));
    }
    Ok(Angles {
        azimuth: parse(a)? as f32,
        elevation: elevation as f32,
    })
}

/// `--proxy-faces`: a face count, or `off` for none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProxyFacesArg(pub Option<usize>);

impl std::fmt::Display for ProxyFacesArg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(n) => write!(f, "{n}"),
            None => write!(f, "off"),
        }
    }
}

/// `--proxy-faces N|off`.
fn parse_proxy_faces(text: &str) -> Result<ProxyFacesArg, String> {
    match text.trim() {
        "off" => Ok(ProxyFacesArg(None)),
        t => t
            .parse()
            .map(|n| ProxyFacesArg(Some(n)))
            .map_err(|_| format!("`{t}` is neither a face count nor `off`")),
    }
}

/// Bytes, with an optional K/M/G/T suffix (powers of 1024, `B` and `iB` allowed).
/// `--detail`: a level name or a number in [0, 1].
fn parse_detail(text: &str) -> Result<Detail, String> {
    text.parse::<Detail>().map_err(|e| e.to_string())
}

fn parse_bytes(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let lower = t.to_ascii_lowercase();
    let stripped = lower
        .strip_suffix("ib")
        .or_else(|| lower.strip_suffix('b'))
        .unwrap_or(&lower);
    let (digits, shift) = match stripped.chars().last() {
        Some('k') => (&stripped[..stripped.len() - 1], 10),
        Some('m') => (&stripped[..stripped.len() - 1], 20),
        Some('g') => (&stripped[..stripped.len() - 1], 30),
        Some('t') => (&stripped[..stripped.len() - 1], 40),
        _ => (stripped, 0),
    };
    let digits = digits.trim();
    // clap's message quotes the value already.
    let too_large = || "more than 2^64 − 1 bytes".to_string();
    // Whole numbers exactly: through f64, u64::MAX itself would round up past the range.
    if let Ok(whole) = digits.parse::<u64>() {
        return whole.checked_mul(1 << shift).ok_or_else(too_large);
    }
    let value: f64 = digits
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite() && *v >= 0.0)
        .ok_or_else(|| format!("`{t}` is not a byte count (e.g. 4G, 512M, 1000000)"))?;
    let bytes = value * (1u64 << shift) as f64;
    // `u64::MAX as f64` is 2^64, the first value that does not fit.
    if bytes >= u64::MAX as f64 {
        return Err(too_large());
    }
    // A positive budget must not become 0, which means something else entirely.
    if value > 0.0 && bytes < 1.0 {
        return Err("less than one byte (0 means half the physical memory)".to_string());
    }
    Ok(bytes as u64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn defaults_map_back_to_the_library_defaults() {
        let cli = Cli::try_parse_from(["segment", "a.off"]).unwrap();
        assert_eq!(cli.segment.decompose.params(), Params::default());
    }

    #[test]
    fn every_parameter_is_an_option_with_the_tables_help_and_the_librarys_default() {
        let command = Cli::command();
        for p in &decompose::PARAMETERS {
            let arg = command
                .get_arguments()
                .find(|a| a.get_long() == Some(p.option))
                .unwrap_or_else(|| panic!("no --{} for {}", p.option, p.name));
            let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
            assert!(help.starts_with(&p.help()), "--{}: {help}", p.option);
            let defaults: Vec<String> = arg
                .get_default_values()
                .iter()
                .map(|v| v.to_string_lossy().into_owned())
                .collect();
            match p.default_value() {
                decompose::params::Value::Unset => assert!(defaults.is_empty(), "{}", p.name),
                v => assert_eq!(defaults, [v.to_string()], "{}", p.name),
            }
        }
    }

    #[test]
    fn a_value_out_of_the_tables_range_is_refused_by_its_option() {
        use decompose::params::Range;
        let mut checked = 0;
        for p in &decompose::PARAMETERS {
            let bad = match p.range {
                Range::Real { hi, .. } => (hi + 1.0).to_string(),
                Range::Count { max: Some(max), .. } => (max + 1).to_string(),
                Range::Count { min, .. } if min > 0 => (min - 1).to_string(),
                // Names and detail levels are refused by clap's parser (a usage error).
                _ => continue,
            };
            let option = format!("--{}", p.option);
            let matches = Cli::command()
                .try_get_matches_from(["segment", "a.off", &option, &bad])
                .unwrap_or_else(|e| panic!("{option} {bad}: {e}"));
            let cli = Cli::from_arg_matches(&matches).expect("parses");
            let err = cli
                .segment
                .decompose
                .checked_params(&matches)
                .expect_err(&option)
                .to_string();
            assert_eq!(err, format!("{option} {bad} is invalid: {}", p.reason()));
            checked += 1;
        }
        assert!(checked >= 12, "{checked}");
    }

    #[test]
    fn values_parse() {
        assert_eq!(parse_bytes("4G").unwrap(), 4 << 30);
        assert_eq!(parse_bytes("512MiB").unwrap(), 512 << 20);
        assert_eq!(parse_bytes("1000").unwrap(), 1000);
        assert!(parse_bytes("lots").is_err());
        assert_eq!(
            parse_proxy_faces("30000").unwrap(),
            ProxyFacesArg(Some(30000))
        );
        assert_eq!(parse_proxy_faces("off").unwrap(), ProxyFacesArg(None));
        assert!(parse_proxy_faces("-3").is_err());
        assert_eq!(parse_shard("1/4").unwrap(), Shard { index: 1, count: 4 });
        assert!(parse_shard("4/4").is_err());
        assert_eq!(
            parse_size("640x480").unwrap(),
            ImageSize {
                width: 640,
                height: 480
            }
        );
        assert_eq!(parse_view("-30,10").unwrap().azimuth, -30.0);
    }

    #[test]
    fn face_lists_parse() {
        assert_eq!(parse_face_list("10,11,12").unwrap().0, [10, 11, 12]);
        assert_eq!(parse_face_list("3-5,1").unwrap().0, [3, 4, 5, 1]);
        assert_eq!(
            parse_face_list("7 8\n# a comment\n9-10 # more\n,2")
                .unwrap()
                .0,
            [7, 8, 9, 10, 2]
        );
        assert_eq!(
            parse_face_list("x").unwrap_err(),
            "`x` is not a face number or a range A-B"
        );
        assert_eq!(
            parse_face_list("1,-3").unwrap_err(),
            "`-3` is not a face number or a range A-B"
        );
        assert_eq!(
            parse_face_list("5-3").unwrap_err(),
            "range `5-3` runs backwards"
        );
        assert_eq!(
            parse_face_list(" , # nothing").unwrap_err(),
            "no face numbers given"
        );
        assert!(parse_face_list("0-4294967295").is_err());
    }

    #[test]
    fn edit_takes_one_operation() {
        let parse = |args: &[&str]| {
            Cli::try_parse_from(
                ["segment", "edit", "m.obj", "l.seg", "--out", "n.seg"]
                    .iter()
                    .chain(args),
            )
        };
        let Some(Command::Edit(e)) = parse(&["--split", "1", "2"]).unwrap().command else {
            panic!("edit parses");
        };
        assert_eq!(e.split, Some(vec![1, 2]));
        let Some(Command::Edit(e)) = parse(&["--paint", "1-3", "--label", "0", "--snap", "2"])
            .unwrap()
            .command
        else {
            panic!("edit parses");
        };
        assert_eq!(
            (e.paint, e.label, e.snap),
            (Some(FaceList(vec![1, 2, 3])), Some(0), Some(2))
        );
        assert!(parse(&["--snap", "3"]).is_ok(), "a snap alone");
        for bad in [
            &[][..],
            &["--split", "1"],
            &["--split", "1", "2", "--merge", "0", "1"],
            &["--merge", "0"],
            &["--paint", "1,2"],
            &["--paint", "1", "--paint-file", "f", "--label", "0"],
            &["--split", "1", "2", "--snap", "2"],
            &["--snap", "0"],
            &["--label", "1"],
            &["--snap", "2", "--label", "1"],
        ] {
            assert!(parse(bad).is_err(), "{bad:?} must be refused");
        }
    }

    #[test]
    fn elevation_bound_is_the_open_interval_it_names() {
        assert_eq!(parse_view("0,-89.99999").unwrap().elevation, -89.99999);
        assert!(parse_view("0,89.9999999999").is_ok());
        let e = parse_view("0,-90").unwrap_err();
        assert_eq!(e, "elevation -90° is not in (-90°, 90°)");
        let e = parse_view("0,90.0000000001").unwrap_err();
        assert!(e.starts_with("elevation 90.0000000001° "), "{e}");
    }

    #[test]
    fn byte_counts_that_round_to_zero_or_overflow_are_refused() {
        assert_eq!(parse_bytes("0").unwrap(), 0);
        assert_eq!(parse_bytes("0.5K").unwrap(), 512);
        assert_eq!(parse_bytes("18446744073709551615").unwrap(), u64::MAX);
        assert_eq!(parse_bytes("16777215T").unwrap(), (16777215u64) << 40);
        for tiny in ["0.5", "1e-300", "0.0001K"] {
            let e = parse_bytes(tiny).unwrap_err();
            assert!(e.contains("less than one byte"), "{tiny}: {e}");
        }
        for huge in [
            "18446744073709551616",
            "100000000000000000000",
            "99999999T",
            "16777216T",
            "1.9e19",
            "1e300",
        ] {
            let e = parse_bytes(huge).unwrap_err();
            assert!(e.contains("more than 2^64"), "{huge}: {e}");
        }
    }

    fn invalid(args: &[&str]) -> String {
        let matches = Cli::command()
            .try_get_matches_from(std::iter::once("segment").chain(args.iter().copied()))
            .unwrap();
        let cli = Cli::from_arg_matches(&matches).unwrap();
        cli.segment
            .decompose
            .checked_params(&matches)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn out_of_range_values_are_named_by_their_option_as_typed() {
        assert_eq!(
            invalid(&["a.off", "--levels", "0"]),
            "--levels 0 is invalid: must be at least 1"
        );
        assert_eq!(
            invalid(&["a.off", "-s", "0"]),
            "--segments 0 is invalid: must be at least 1"
        );
        assert_eq!(
            invalid(&["a.off", "-k", "1"]),
            "--k 1 is invalid: must be in [2, 64]"
        );
        assert_eq!(
            invalid(&["a.off", "--eta-convex", "0"]),
            "--eta-convex 0 is invalid: must be a number in (0, 1]"
        );
        assert_eq!(
            invalid(&["a.off", "--epsilon", "0.49999999999"]),
            "--epsilon 0.49999999999 is invalid: must be a number in [0, 0.5) \
             (as a 32-bit float it is 0.5)"
        );
        assert_eq!(
            invalid(&["a.off", "--delta", "NaN"]),
            "--delta NaN is invalid: must be a number in [0, 1]"
        );
    }
}
