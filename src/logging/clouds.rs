//! A branch's node clouds besides its reachable nodes, as both the 3D
//! world (`workspace.rs`) and the 2D views (`slice2d.rs`) draw them: one
//! list, so that the two views show the same sets in the same colours.

use std::borrow::Cow;

use rerun::Color;

use super::{branch_color, colors, shade};
use crate::workspace::{BranchWorkspace, NodeSet, Workspace};

/// One cloud of a branch's nodes.
pub(crate) struct Cloud<'a> {
    /// The entity under the branch's path.
    pub path: &'static str,
    /// Its nodes (every layer: the views keep theirs).
    pub nodes: Cow<'a, NodeSet>,
    /// Its colour.
    pub color: Color,
    /// Its radius as a multiple of the view's node radius: (2D, 3D).
    pub scale: [f32; 2],
    /// Its label in the 3D world (hidden until hovered), if any.
    pub label: Option<&'static str>,
}

/// The clouds of branch `bw` after its reachable nodes, in drawing order:
/// what gravity closes (under gravity), the external boundary, the
/// barriers, what the structure closes (with beams), and after proofs the
/// undecided nodes and the barriers next to them.
pub(crate) fn clouds<'a>(ws: &Workspace, bw: &'a BranchWorkspace) -> Vec<Cloud<'a>> {
    let cloud = |path, nodes, color, scale, label| Cloud {
        path,
        nodes,
        color,
        scale,
        label,
    };
    let mut out = Vec::new();
    if ws.structure.support().is_some() {
        out.push(cloud(
            "closed_by_gravity",
            Cow::Borrowed(&bw.closed_by_gravity),
            shade(colors::CLOSED_BY_GRAVITY, 1.0),
            [0.8, 0.8],
            Some("closed by gravity"),
        ));
    }
    out.push(cloud(
        "boundary",
        Cow::Owned(bw.boundary.difference(&bw.barrier)),
        shade(branch_color(bw.branch), 0.45),
        [1.1, 1.2],
        None,
    ));
    out.push(cloud(
        "barrier",
        Cow::Borrowed(&bw.barrier),
        shade(colors::BARRIER, 1.0),
        [1.4, 1.6],
        Some("internal barrier"),
    ));
    if !ws.structure.is_empty() {
        out.push(cloud(
            "closed_by_structure",
            Cow::Borrowed(&bw.closed_by_structure),
            shade(colors::CLOSED, 1.0),
            [0.8, 0.8],
            Some("closed by the structure"),
        ));
    }
    if bw.proof.is_some() {
        out.push(cloud(
            "undecided",
            Cow::Borrowed(&bw.undecided),
            shade(colors::UNDECIDED, 1.0),
            [1.2, 1.4],
            Some("undecided: no proof, no witness"),
        ));
        out.push(cloud(
            "uncertain_barrier",
            Cow::Borrowed(&bw.uncertain_barrier),
            shade(colors::UNCERTAIN, 1.0),
            [1.5, 1.4],
            Some("barrier next to undecided nodes"),
        ));
    }
    out
}
