//! The default layout of a recording.

use rerun::RecordingStream;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, Horizontal, SelectionPanel, Spatial3DView,
    TextDocumentView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

use crate::error::Result;

/// Sends the default layout: the workspace with the trajectory (timeline
/// `step`) and with the barrier inspection (timeline `barrier`), the plots,
/// the summary and the event log.
pub fn send_blueprint(rec: &RecordingStream) -> Result<()> {
    let trajectory_view = Spatial3DView::new("Workspace and trajectory (timeline: step)")
        .with_origin("/world")
        .with_contents(["+ /world/**", "- /world/inspection/**"]);
    let inspection_view = Spatial3DView::new("Barrier inspection (timeline: barrier)")
        .with_origin("/world")
        .with_contents(["+ /world/**", "- /world/trajectory/**"]);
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
            inspection_view.into(),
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
        .with_time_panel(TimePanel::new().with_timeline("step"))
        .send(rec, BlueprintActivation::default())?;
    Ok(())
}
