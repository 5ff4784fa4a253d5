"""A workspace in the Rerun viewer, from Python (``pip install
rerun-sdk==0.36.3``): each branch's reachable nodes as a point cloud,
their boundary and the internal barriers in their own colours, at the
nodes' positions of foot B in {A} (cm).

>>> import rerun as rr, hyrecro, hyrecro.viewer
>>> rr.init("hyrecro")
>>> hyrecro.viewer.log_workspace(ws)       # then rr.notebook_show() or rr.save(path)
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from . import Workspace

#: Colours (RGB): reachable grey-blue, boundary white, barrier red.
REACHABLE = (90, 140, 200)
BOUNDARY = (235, 235, 235)
BARRIER = (230, 40, 40)


def log_workspace(ws: Workspace, recording=None, entity: str = "workspace",
                  radius: Optional[float] = None) -> None:
    """Logs ``ws`` under ``entity/<branch>/{reachable,boundary,barrier}``
    as ``rr.Points3D`` (static), with the summary as a markdown document;
    ``recording`` a ``rr.RecordingStream`` (default: the global one)."""
    import rerun as rr

    table = ws.nodes()
    px = table.column("px").to_numpy()
    py = table.column("py").to_numpy()
    pz = table.column("pz").to_numpy()
    s1 = table.column("sigma1").to_numpy()
    s2 = table.column("sigma2").to_numpy()
    positions = np.stack([px, py, pz], axis=1)
    if radius is None:
        # 0.4 of the finest grid spacing (cm).
        steps = [np.diff(np.unique(c)).min() for c in (px, py, pz) if np.unique(c).size > 1]
        radius = 0.4 * float(min(steps)) if steps else 0.5
    for sigma1, sigma2 in ws.branches:
        rows = (s1 == sigma1) & (s2 == sigma2)
        name = f"{entity}/sigma1={sigma1:+d},sigma2={sigma2:+d}"
        for kind, colour in (("reachable", REACHABLE), ("boundary", BOUNDARY),
                             ("barrier", BARRIER)):
            mask = table.column(kind).to_numpy(zero_copy_only=False)[rows]
            rr.log(f"{name}/{kind}",
                   rr.Points3D(positions[rows][mask], colors=[colour], radii=[radius]),
                   static=True, recording=recording)
    rr.log(f"{entity}/summary", rr.TextDocument(ws.report(), media_type="text/markdown"),
           static=True, recording=recording)
