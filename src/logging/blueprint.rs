//! The default layout of a recording.

use rerun::RecordingStream;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel,
    Spatial3DView, Tabs, TextDocumentView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

use crate::error::Result;
use crate::workspace::Workspace;

/// Sends the default layout: the workspace with the trajectory (timeline
/// `step`) and with the barrier inspection (timeline `barrier`) or the
/// postures the structure forbids (timeline `structure`), the plots, the
/// summary and the event log; the time panel opens on `timeline`.
pub fn send_blueprint(rec: &RecordingStream, ws: &Workspace, timeline: &str) -> Result<()> {
    let trajectory_view = Spatial3DView::new("Workspace and trajectory (timeline: step)")
        .with_origin("/world")
        .with_contents([
            "+ /world/**",
            "- /world/inspection/**",
            "- /world/structure/**",
        ]);
    let inspection_view = Spatial3DView::new("Barrier inspection (timeline: barrier)")
        .with_origin("/world")
        .with_contents([
            "+ /world/**",
            "- /world/trajectory/**",
            "- /world/structure/**",
        ]);
    // The structure and the robot alone's posture, without the clouds that
    // would hide it: the nodes the structure closes only.
    let mut contents = vec![
        "+ /world/scene/**".to_string(),
        "+ /world/structure/**".into(),
    ];
    contents.extend(
        ws.branches
            .iter()
            .map(|b| format!("+ /world/workspace/{}/closed_by_structure", b.branch.path())),
    );
    let structure_view = Spatial3DView::new("Closed by the structure (timeline: structure)")
        .with_origin("/world")
        .with_contents(contents);
    let mut tabs: Vec<ContainerLike> = vec![inspection_view.into(), structure_view.into()];
    if timeline == "structure" {
        tabs.reverse();
    }
    let layout = Horizontal::new([
        Vertical::new([
            trajectory_view.into(),
            TimeSeriesView::new("Actuator lengths (cm)")
                .with_origin("/plots/actuators")
                .into(),
        ])
        .with_row_shares([3.0, 1.0])
        .into(),
        Vertical::new([
            Tabs::new(tabs).into(),
            TimeSeriesView::new("Smallest leg separation (cm)")
                .with_origin("/plots")
                .with_contents(["+ /plots/separation", "+ /plots/inspection_separation"])
                .into(),
            TextDocumentView::new("Summary")
                .with_origin("/summary")
                .into(),
            TextLogView::new("Events").with_origin("/events").into(),
        ])
        .with_row_shares([3.0, 1.0, 1.5, 1.0])
        .into(),
    ])
    .with_column_shares([3.0, 2.0]);
    Blueprint::new(layout)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline(timeline))
        .send(rec, BlueprintActivation::default())?;
    Ok(())
}
