//! A library user's climb: the shipped Warren truss from its bottom chord
//! to its top chord — footholds on the members' faces, the fewest steps,
//! every step's motion checked — printed step by step, written as
//! climb.json's text and logged to a Rerun recording.
//!
//!     cargo run --release --example climb_to_rerun [-- OUT.rrd]
//!     rerun OUT.rrd        # default OUT.rrd: climb.rrd
//!
//! The file states the Earth's gravity, which the shipped robot cannot
//! hold; the climb here is the geometry's (as `hyrecro climb --no-gravity`).

use hyrecro::climbing::{self, ClimbOptions, ClimbReport, ClimbStructure, Source};
use hyrecro::logging::{self, Recorder, Sink};
use hyrecro::robot::DEFAULT_ROBOT_TOML;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "climb.rrd".into());
    let robot = hyrecro::Robot::default();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/structures/warren_truss.toml"
    );
    let text = std::fs::read_to_string(path)?;
    let mut s = ClimbStructure::from_toml_str(&text, path, &robot)?;
    s.beams = s.beams.with_gravity(None);
    let climb = climbing::climb(&robot, &s, &ClimbOptions::default())?;
    println!("{}", climb.describe(&s));
    for (k, step) in climb.steps.iter().enumerate() {
        let onto = &s.beams[step.to.beam].name;
        println!("  step {}: foot {:?} onto {onto}", k + 1, step.moving);
    }
    // climb.json, with the files it was planned from.
    let sources = [
        Source::new(&robot.name, "embedded", DEFAULT_ROBOT_TOML.as_bytes()),
        Source::new(&s.name, path, text.as_bytes()),
    ];
    let json = ClimbReport::new(&robot, &s, &climb, sources).to_json_text();
    println!("climb.json: {} bytes", json.len());
    // The recording: the structure, the robot at every sample, the steps.
    let recorder = Recorder::new(&Sink::Save(out.clone().into()))?;
    logging::log_climb(&recorder.rec, &robot, &s, &climb)?;
    recorder.finish()?;
    println!("wrote {out}");
    Ok(())
}
