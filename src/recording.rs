//! Reading an `.rrd` recording back: which entities it holds, on which
//! timelines, with how many instances and which texts. Used by the tests and
//! by `hyrecro rrd-summary` to check what a recording contains without the viewer.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use rerun::external::arrow::array::{Array, StringArray};
use rerun::log::{Chunk, LogMsg};

use crate::error::{Error, Result};

/// What a recording holds for one entity path.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EntitySummary {
    /// Rows logged as static data.
    pub static_rows: usize,
    /// Rows logged on some timeline.
    pub temporal_rows: usize,
    /// Timelines the entity was logged on (besides static).
    pub timelines: BTreeSet<String>,
    /// Instances in the last row of each component, e.g. `Points3D:positions` → 23750.
    pub instances: BTreeMap<String, usize>,
    /// Every text of `TextLog:text` / `TextDocument:text`, in file order.
    pub texts: Vec<String>,
}

/// What a recording holds (recording store only; the blueprint is counted apart).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordingSummary {
    /// Entities by path (without the leading `/`).
    pub entities: BTreeMap<String, EntitySummary>,
    /// Distinct time values per timeline.
    pub timelines: BTreeMap<String, BTreeSet<i64>>,
    /// Messages in the blueprint store (the default layout).
    pub blueprint_messages: usize,
}

/// Decodes an `.rrd` file with the SDK's own decoder.
pub fn read_recording(path: &Path) -> Result<RecordingSummary> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let reader = std::io::BufReader::new(file);
    let mut summary = RecordingSummary::default();
    for msg in re_log_encoding::DecoderApp::decode_lazy(reader) {
        let msg = msg.map_err(|e| Error::Rerun(format!("{}: {e}", path.display())))?;
        let LogMsg::ArrowMsg(store, arrow) = msg else {
            continue;
        };
        if store.is_blueprint() {
            summary.blueprint_messages += 1;
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| Error::Rerun(e.to_string()))?;
        add_chunk(&mut summary, &chunk);
    }
    Ok(summary)
}

fn add_chunk(summary: &mut RecordingSummary, chunk: &Chunk) {
    let path = chunk.entity_path().to_string();
    let entity = summary
        .entities
        .entry(path.trim_start_matches('/').to_string())
        .or_default();
    if chunk.is_static() {
        entity.static_rows += chunk.num_rows();
    } else {
        entity.temporal_rows += chunk.num_rows();
    }
    for (name, column) in chunk.timelines() {
        entity.timelines.insert(name.to_string());
        summary
            .timelines
            .entry(name.to_string())
            .or_default()
            .extend(column.times_raw().iter().copied());
    }
    for column in chunk.components().values() {
        let name = column.descriptor.component.to_string();
        let list = &column.list_array;
        if list.is_empty() {
            continue;
        }
        entity
            .instances
            .insert(name.clone(), list.value_length(list.len() - 1) as usize);
        if name.ends_with(":text")
            && let Some(strings) = list.values().as_any().downcast_ref::<StringArray>()
        {
            entity
                .texts
                .extend((0..strings.len()).map(|k| strings.value(k).to_string()));
        }
    }
}
