//! `hyrecro climb`: the steps that take the robot from the structure's
//! start stance to its goal; climb.json and a recording.

use anyhow::Result;
use hyrecro::climbing::{self, ClimbOptions, ClimbReport, ClimbStructure, ClimbTimeline, Source};
use hyrecro::files::write_atomically;
use hyrecro::logging::{self, Recorder};

use super::commands::ClimbArgs;
use super::rename_fields;

/// Reads the structure, plans the climb, writes climb.json and the recording.
pub fn run_climb(args: &ClimbArgs) -> Result<()> {
    let robot = args.robot.load()?;
    let actuators = args.table.checked(&robot)?;
    let text =
        std::fs::read(&args.structure).map_err(|e| hyrecro::Error::io(&args.structure, e))?;
    let origin = args.structure.display().to_string();
    let mut s = ClimbStructure::from_toml_str(&String::from_utf8_lossy(&text), &origin, &robot)?;
    let gravity = args.gravity.apply(s.beams.gravity())?;
    s.beams = s.beams.with_gravity(gravity);
    if let Some(goal) = &args.goal {
        s.goal = s.parse_goal(goal, &robot, "--goal")?;
        s.tour.clear();
    }
    let mut options = ClimbOptions::default();
    options.lattice.spacing = args.spacing;
    options.lattice.yaw_step_deg = args.yaw_step;
    options.samples = args.samples;
    options.max_steps = args.max_steps;
    options.seed = args.seed;
    options.proof_boxes = args.proof_boxes;
    options.max_memory_mib = args.max_memory;
    options.exact_pairs = args.exact_pairs;
    options.motion.joint.seed = args.seed;
    let names = [
        ("spacing", "--spacing"),
        ("yaw_step_deg", "--yaw-step"),
        ("samples", "--samples"),
    ];
    let stem = args
        .structure
        .file_stem()
        .map_or("climb".into(), |s| s.to_string_lossy().into_owned());
    let recorder = Recorder::new(&args.sink.sink(&format!("climb-{stem}.rrd")))?;
    let climb = climbing::climb(&robot, &s, &options).map_err(|e| rename_fields(e, &names))?;
    let robot_source = match &args.robot.robot {
        Some(p) => Source::new(&robot.name, &p.display().to_string(), &std::fs::read(p)?),
        None => Source::new(
            &robot.name,
            "embedded",
            hyrecro::robot::DEFAULT_ROBOT_TOML.as_bytes(),
        ),
    };
    let sources = [robot_source, Source::new(&s.name, &origin, &text)];
    let report = ClimbReport::new(&robot, &s, &climb, sources);
    let json = report.to_json_text();
    write_atomically(&args.out, |out| writeln!(out, "{json}"))?;
    let table = match actuators {
        Some(path) if !climb.steps.is_empty() => {
            let timeline = ClimbTimeline::new(&robot, &climb)?;
            write_atomically(path, |out| timeline.write_csv(out, args.table.rate))?;
            Some(path)
        }
        _ => None,
    };
    logging::log_climb(&recorder.rec, &robot, &s, &climb)?;
    let saved = recorder.finish()?;
    if !args.quiet {
        println!("{}", climb.describe(&s));
        if let Some(d) = report.duration_s.filter(|_| !climb.steps.is_empty()) {
            println!("duration by the time law: {d:.1} s");
        }
        println!("wrote {}", args.out.display());
        if let Some(path) = table {
            println!("wrote {}", path.display());
        }
        if let Some(path) = &saved {
            println!("wrote {}", path.display());
        }
    }
    args.sink.serve_if_asked(saved.as_deref())?;
    Ok(())
}
