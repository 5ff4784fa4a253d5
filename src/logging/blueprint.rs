//! The default layout of a recording, written as blueprint entities.
//!
//! Rerun 0.36.3's Rust blueprint API builds views with private ids, so the
//! properties it has no setter for — the 3D camera (`EyeControls3D`), the
//! 2D bounds (`VisualBounds2D`), the active tab — cannot be attached to
//! them. This module writes the same archetypes the SDK writes
//! (`ViewportBlueprint`, `ContainerBlueprint`, `ViewBlueprint`,
//! `ViewContents`, panels) with ids of its own, derived from a counter so
//! that a recording's layout is reproducible, and the properties beside
//! them, as the Python SDK does (`view/<id>/EyeControls3D`).

use rerun::RecordingStream;
use rerun::external::re_log_types::{BlueprintActivationCommand, RecordingId};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, EyeControls3D, PanelBlueprint, TimePanelBlueprint, ViewBlueprint,
    ViewContents, ViewportBlueprint, VisualBounds2D,
};
use rerun::external::re_sdk_types::blueprint::components::{
    ActiveTab, AutoLayout, AutoViews, ColumnShare, ContainerKind, IncludedContent, PanelState,
    PlayState, QueryExpression, RootContainer, RowShare, TimelineName, ViewClass,
};
use rerun::external::re_sdk_types::datatypes::{self, Range2D, Uuid};

use super::error::Result;

/// The kind of a view, as the viewer names its class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ViewKind {
    /// A 2D spatial view.
    Spatial2D,
    /// A 3D spatial view.
    Spatial3D,
    /// Scalars over a timeline.
    TimeSeries,
    /// A text document (Markdown).
    TextDocument,
    /// A text log.
    TextLog,
}

impl ViewKind {
    fn class(self) -> &'static str {
        match self {
            ViewKind::Spatial2D => "2D",
            ViewKind::Spatial3D => "3D",
            ViewKind::TimeSeries => "TimeSeries",
            ViewKind::TextDocument => "TextDocument",
            ViewKind::TextLog => "TextLog",
        }
    }
}

/// Where a 3D view's camera starts: its position, the point it looks at,
/// and its up direction, in the view's frame (frame {A}, cm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Eye {
    pub position: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
}

/// One view of the layout.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct View {
    pub kind: ViewKind,
    pub name: String,
    pub origin: String,
    /// Entity-path filter expressions (`+ /world/**`, `- /world/robot/**`).
    pub contents: Vec<String>,
    /// The 3D camera (3D views only).
    pub eye: Option<Eye>,
    /// The visible rectangle [x_min, x_max, y_min, y_max] (2D views only).
    pub bounds: Option<[f64; 4]>,
    /// An entity the 3D camera tracks (a camera entity: its pose is the
    /// view's eye).
    pub tracking: Option<String>,
}

impl View {
    /// A view of `kind` named `name` showing `contents` under `origin`.
    pub fn new(kind: ViewKind, name: impl Into<String>, origin: &str, contents: &[String]) -> Self {
        View {
            kind,
            name: name.into(),
            origin: origin.into(),
            contents: contents.to_vec(),
            eye: None,
            bounds: None,
            tracking: None,
        }
    }

    /// The same view with its camera tracking `entity`.
    pub fn tracking(self, entity: &str) -> Self {
        View {
            tracking: Some(entity.to_string()),
            ..self
        }
    }

    /// The same view with its camera set.
    pub fn with_eye(self, eye: Eye) -> Self {
        View {
            eye: Some(eye),
            ..self
        }
    }

    /// The same view showing the rectangle `bounds` first.
    pub fn with_bounds(self, bounds: [f64; 4]) -> Self {
        View {
            bounds: Some(bounds),
            ..self
        }
    }
}

/// A container or a view.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Node {
    /// Side by side, with relative widths.
    Row(Vec<Node>, Vec<f32>),
    /// Side by side, with relative widths, under a name (a tab's title).
    NamedRow(String, Vec<Node>, Vec<f32>),
    /// Stacked, with relative heights.
    Column(Vec<Node>, Vec<f32>),
    /// Tabs, the one at the index shown first.
    Tabs(Vec<Node>, usize),
    /// A view.
    View(View),
}

/// How the time panel opens.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TimeSettings {
    /// The timeline shown; `None` hides the time panel (nothing is timed).
    pub timeline: Option<String>,
    /// Open at the timeline's last time (e.g. a trajectory's blocked step)
    /// rather than its first.
    pub follow: bool,
}

/// Deterministic ids: a version-4-shaped UUID from a counter.
struct Ids(u64);

impl Ids {
    fn next(&mut self) -> Uuid {
        self.0 += 1;
        let mut z = self.0.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x6879_7265_6372_6f00;
        let mut bytes = [0u8; 16];
        for chunk in bytes.chunks_mut(8) {
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            chunk.copy_from_slice(&(z ^ (z >> 31)).to_le_bytes());
        }
        bytes[6] = (bytes[6] & 0x0f) | 0x40;
        bytes[8] = (bytes[8] & 0x3f) | 0x80;
        Uuid { bytes }
    }
}

/// Logs `node` and its children to the blueprint stream `bp`; returns its
/// blueprint path and id.
fn log_node(bp: &RecordingStream, node: &Node, ids: &mut Ids) -> Result<(String, Uuid)> {
    let (kind, children, shares, active, name): (
        ContainerKind,
        &[Node],
        &[f32],
        Option<usize>,
        Option<&String>,
    ) = match node {
        Node::View(view) => return log_view(bp, view, ids),
        Node::Row(c, s) => (ContainerKind::Horizontal, c, s, None, None),
        Node::NamedRow(n, c, s) => (ContainerKind::Horizontal, c, s, None, Some(n)),
        Node::Column(c, s) => (ContainerKind::Vertical, c, s, None, None),
        Node::Tabs(c, a) => (ContainerKind::Tabs, c, &[], Some(*a), None),
    };
    let paths = children
        .iter()
        .map(|c| log_node(bp, c, ids).map(|(path, _)| path))
        .collect::<Result<Vec<_>>>()?;
    let id = ids.next();
    let path = format!("container/{id}");
    let mut arch = ContainerBlueprint::new(kind).with_contents(
        paths
            .iter()
            .map(|p| IncludedContent(datatypes::EntityPath(p.clone().into()))),
    );
    if !shares.is_empty() {
        let shares = shares.iter().map(|&s| datatypes::Float32(s));
        arch = match kind {
            ContainerKind::Horizontal => arch.with_col_shares(shares.map(ColumnShare)),
            _ => arch.with_row_shares(shares.map(RowShare)),
        };
    }
    if let Some(name) = name {
        arch = arch.with_display_name(name.clone());
    }
    if let Some(a) = active.and_then(|a| paths.get(a)) {
        arch = arch.with_active_tab(ActiveTab(datatypes::EntityPath(a.clone().into())));
    }
    bp.log(path.as_str(), &arch)?;
    Ok((path, id))
}

fn log_view(bp: &RecordingStream, view: &View, ids: &mut Ids) -> Result<(String, Uuid)> {
    let id = ids.next();
    let path = format!("view/{id}");
    bp.log(
        format!("{path}/ViewContents"),
        &ViewContents::new(
            view.contents
                .iter()
                .map(|q| QueryExpression(q.clone().into())),
        ),
    )?;
    bp.log(
        path.as_str(),
        &ViewBlueprint::new(ViewClass(view.kind.class().into()))
            .with_display_name(view.name.clone())
            .with_space_origin(view.origin.clone()),
    )?;
    if view.eye.is_some() || view.tracking.is_some() {
        let mut controls = EyeControls3D::new();
        if let Some(eye) = view.eye {
            controls = controls
                .with_position(eye.position)
                .with_look_target(eye.target)
                .with_eye_up(eye.up);
        }
        if let Some(entity) = &view.tracking {
            controls = controls.with_tracking_entity(entity.as_str());
        }
        bp.log(format!("{path}/EyeControls3D"), &controls)?;
    }
    if let Some([x0, x1, y0, y1]) = view.bounds {
        bp.log(
            format!("{path}/VisualBounds2D"),
            &VisualBounds2D::new(Range2D {
                x_range: [x0, x1].into(),
                y_range: [y0, y1].into(),
            }),
        )?;
    }
    Ok((path, id))
}

/// Sends the layout `root` to the recording `rec`, with the blueprint and
/// selection panels collapsed and the time panel as `time` says, and makes
/// it the recording's active and default layout.
pub(crate) fn send(rec: &RecordingStream, root: &Node, time: &TimeSettings) -> Result<()> {
    let app = rec
        .store_info()
        .map(|info| info.application_id().clone())
        .unwrap_or_else(|| super::APP_ID.into());
    let (bp, storage) = rerun::RecordingStreamBuilder::new(app)
        .recording_id(RecordingId::random())
        .blueprint()
        .memory()?;
    bp.set_time_sequence("blueprint", 0);
    let mut ids = Ids(0);
    // The viewport's root is a container: a lone view goes into tabs.
    let root = match root {
        Node::View(_) => &Node::Tabs(vec![root.clone()], 0),
        other => other,
    };
    let (_, root_id) = log_node(&bp, root, &mut ids)?;
    let viewport = ViewportBlueprint::new()
        .with_root_container(RootContainer(root_id))
        .with_auto_layout(AutoLayout(false.into()))
        .with_auto_views(AutoViews(false.into()));
    bp.log("viewport", &viewport)?;
    let collapsed = PanelBlueprint::new().with_state(PanelState::Collapsed);
    bp.log("blueprint_panel", &collapsed)?;
    bp.log("selection_panel", &collapsed)?;
    let time_panel = match &time.timeline {
        Some(t) => TimePanelBlueprint::new()
            .with_state(PanelState::Expanded)
            .with_timeline(TimelineName(t.clone().into()))
            .with_play_state(if time.follow {
                PlayState::Following
            } else {
                PlayState::Paused
            }),
        None => TimePanelBlueprint::new().with_state(PanelState::Hidden),
    };
    bp.log("time_panel", &time_panel)?;
    bp.flush_blocking()?;
    let msgs = storage.take();
    let Some(first) = msgs.first() else {
        return Ok(());
    };
    let activation = BlueprintActivationCommand {
        blueprint_id: first.store_id().clone(),
        make_active: true,
        make_default: true,
    };
    rec.send_blueprint(msgs, activation);
    Ok(())
}
