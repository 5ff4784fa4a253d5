"""HyReCRo from Python: the biped climbing robot's workspace, barriers,
motion planning and climbing, on the Rust core crate.

Units and frames are the library's (docs/model.md): lengths in cm, angles
in degrees in every dict (postures as plan.json writes them: ``phi1_a,
phi2_a, psi_a, theta_a, phi1_b, phi2_b, psi_b, theta_b``), poses of foot B
in foot A's frame {A} as ``{"position": [x, y, z], "rotation": [[...],
[...], [...]]}`` (rows).

>>> import hyrecro
>>> ws = hyrecro.compute(hyrecro.Robot.default(), hyrecro.Scene.example(1))
>>> table = ws.nodes()                      # pyarrow.Table, as nodes.parquet
>>> ws.reachable((1, 1)).shape              # numpy, shaped as the grid
(200, 200)

Every computation releases the GIL; errors raise :class:`HyrecroError`
(a ``ValueError``) with the library's message, which names the field.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Callable, Dict, Optional, Sequence, Tuple, Union

import numpy as np

from . import _hyrecro
from ._hyrecro import HyrecroError

__all__ = [
    "HyrecroError",
    "Robot",
    "Scene",
    "Workspace",
    "compute",
    "fk",
    "ik",
    "plan",
    "climb",
    "__version__",
]

__version__: str = _hyrecro.__version__

PathOrText = Union[str, "os.PathLike[str]"]
Branch = Tuple[int, int]
Pose = Dict[str, Any]
Posture = Dict[str, float]


def _read(source: PathOrText) -> Tuple[str, str]:
    """(text, origin): the file's contents when ``source`` is a path to a
    file, else ``source`` itself as TOML text."""
    if isinstance(source, os.PathLike):
        path = Path(source)
        return path.read_text(encoding="utf-8"), str(path)
    if "\n" not in source and "=" not in source:
        path = Path(source)
        if not path.is_file():
            raise HyrecroError(f"`{source}`: no such file (and not TOML text)")
        return path.read_text(encoding="utf-8"), str(path)
    return source, "<text>"


class Robot:
    """The robot: geometry, joint limits and collision boxes."""

    def __init__(self, inner: _hyrecro.Robot) -> None:
        self._inner = inner

    @staticmethod
    def default() -> "Robot":
        """The paper's robot (assets/robot/icinco2016.toml)."""
        return Robot(_hyrecro.Robot.default())

    @staticmethod
    def from_toml(source: PathOrText) -> "Robot":
        """A robot from a TOML file (a path) or TOML text; a bad file raises
        :class:`HyrecroError` naming the key."""
        text, origin = _read(source)
        return Robot(_hyrecro.Robot.from_toml_text(text, origin))

    @property
    def name(self) -> str:
        return self._inner.name

    @property
    def toml(self) -> str:
        """The TOML text it was read from."""
        return self._inner.toml

    def __repr__(self) -> str:
        return repr(self._inner)


class Scene:
    """A scene: the slice of foot B's poses (grid, orientation, beams) and
    its search defaults."""

    def __init__(self, inner: _hyrecro.Scene) -> None:
        self._inner = inner

    @staticmethod
    def example(n: int) -> "Scene":
        """Example 1 or 2 of the paper."""
        return Scene(_hyrecro.Scene.example(n))

    @staticmethod
    def from_toml(source: PathOrText) -> "Scene":
        """A scene from a TOML file (a path) or TOML text."""
        text, origin = _read(source)
        return Scene(_hyrecro.Scene.from_toml_text(text, origin))

    @property
    def name(self) -> str:
        return self._inner.name

    @property
    def grid(self) -> Tuple[int, int, int, int]:
        """Nodes per axis and layers: (nx, ny, nz, layers)."""
        return self._inner.grid

    def __repr__(self) -> str:
        return repr(self._inner)


class Workspace:
    """A computed workspace: per branch the reachable, boundary and barrier
    nodes and the components; the node table; the summary.

    Arrays are shaped as the grid with its fixed axes dropped and indexed
    ``[ix, iy]`` (a plane), ``[ix, iy, iz]`` (a volume) or ``[ix, iy,
    layer]`` (a stack of orientations).
    """

    def __init__(self, inner: _hyrecro.Workspace) -> None:
        self._inner = inner
        self._dims = inner.dims()

    @property
    def branches(self) -> list:
        """The branches (σ1, σ2) in the table's order; σ1 = 0 in case 2."""
        return list(self._inner.branches())

    @property
    def shape(self) -> Tuple[int, ...]:
        """The arrays' shape."""
        return tuple(n for n in self._dims if n > 1)

    @property
    def engine_seconds(self) -> float:
        """Wall time of the engine (emptiness tests and classification), s."""
        return self._inner.engine_seconds

    def nodes(self):
        """The node table as a ``pyarrow.Table``: the columns and types of
        nodes.parquet, in record batches of at most 2**18 rows (branches in
        order), handed over through the Arrow C stream interface (no copy)."""
        import pyarrow as pa

        return pa.RecordBatchReader.from_stream(self._inner.node_stream()).read_all()

    def summary(self) -> Dict[str, Any]:
        """The dict of summary.json."""
        return json.loads(self._inner.summary_json())

    def report(self) -> str:
        """The engine's report, as the command line prints it."""
        return self._inner.report()

    def _index(self, branch: Union[Branch, int]) -> int:
        if isinstance(branch, int):
            return branch
        branches = self.branches
        key = tuple(branch)
        if key not in branches:
            raise HyrecroError(f"invalid `branch`: {key}: the workspace has {branches}")
        return branches.index(key)

    def _shaped(self, flat: np.ndarray) -> np.ndarray:
        nx, ny, nz, layers = self._dims
        return flat.reshape(layers, nz, ny, nx).transpose(3, 2, 1, 0).squeeze()

    def _mask(self, branch: Union[Branch, int], kind: str) -> np.ndarray:
        raw = self._inner.mask(self._index(branch), kind)
        return self._shaped(np.frombuffer(raw, dtype=np.uint8).astype(bool))

    def reachable(self, branch: Union[Branch, int]) -> np.ndarray:
        """Nodes the branch reaches (R_σ non-empty), bool."""
        return self._mask(branch, "reachable")

    def boundary(self, branch: Union[Branch, int]) -> np.ndarray:
        """Reachable nodes with an unreachable face neighbour, bool."""
        return self._mask(branch, "boundary")

    def barrier(self, branch: Union[Branch, int]) -> np.ndarray:
        """Boundary nodes whose face neighbours all some branch reaches:
        the internal barriers, bool."""
        return self._mask(branch, "barrier")

    def component(self, branch: Union[Branch, int]) -> np.ndarray:
        """Component label per node, uint32: 1 the largest, 0 unreachable."""
        raw = self._inner.components(self._index(branch))
        return self._shaped(np.frombuffer(raw, dtype="<u4").copy())

    def __repr__(self) -> str:
        return f"Workspace(shape={self.shape}, branches={self.branches})"


def compute(
    robot: Robot,
    scene: Scene,
    method: Optional[str] = None,
    grid: Optional[Sequence[int]] = None,
    seed: Optional[int] = None,
    samples: Optional[int] = None,
    structure: bool = True,
    progress: Union[None, bool, Callable[[int, int], Any]] = None,
) -> Workspace:
    """The workspace of ``scene`` for ``robot``, as ``hyrecro workspace``
    computes it.

    ``None`` keeps the scene's own ``[search]`` and grid: ``method`` is
    ``"fast"``, ``"monte-carlo"`` or ``"certified"``; ``grid`` the node
    counts of the free axes (e.g. ``(200, 200)``); ``structure=False``
    leaves the beams out; ``progress`` is a callable ``(done, total)``
    called as (node, branch) pairs are decided, or ``True`` for a tqdm bar.
    The GIL is released while it runs.
    """
    callback = _progress(progress)
    try:
        inner = _hyrecro.compute(
            robot._inner,
            scene._inner,
            method=method,
            grid=None if grid is None else list(grid),
            seed=seed,
            samples=samples,
            structure=structure,
            progress=callback,
        )
    finally:
        if callback is not None and hasattr(callback, "close"):
            callback.close()
    return Workspace(inner)


class _Tqdm:
    """A tqdm bar driven by ``(done, total)``."""

    def __init__(self) -> None:
        from tqdm.auto import tqdm

        self._bar = tqdm(total=0, unit="pair")

    def __call__(self, done: int, total: int) -> None:
        if self._bar.total != total:
            self._bar.reset(total=total)
        self._bar.update(done - self._bar.n)

    def close(self) -> None:
        self._bar.close()


def _progress(progress):
    if progress is True:
        return _Tqdm()
    if progress in (None, False):
        return None
    if not callable(progress):
        raise HyrecroError("invalid `progress`: a callable (done, total), True or None")
    return progress


def fk(robot: Robot, posture: Posture) -> Pose:
    """Forward kinematics: the pose of foot B in {A} for a posture
    (degrees, cm). Joint limits are not checked."""
    return json.loads(_hyrecro.fk(robot._inner, json.dumps(posture)))


def ik(
    robot: Robot,
    pose: Pose,
    branch: Branch,
    decision: Dict[str, float],
) -> Posture:
    """Inverse kinematics on ``branch`` = (σ1, σ2) (σ1 ignored in case 2):
    the posture that puts foot B at ``pose`` with the decision variables
    ``{"phi1_b": deg, "psi_b": cm}`` (and ``"alpha_b": deg`` in case 2).
    Raises :class:`HyrecroError` when the closed form has no solution."""
    sigma1, sigma2 = branch
    return json.loads(
        _hyrecro.ik(
            robot._inner,
            _pose_json(pose),
            int(sigma2),
            json.dumps(decision),
            sigma1=int(sigma1) if sigma1 else None,
        )
    )


def _pose_json(pose: Pose) -> str:
    rotation = np.asarray(pose["rotation"], dtype=float).tolist()
    position = np.asarray(pose["position"], dtype=float).tolist()
    extra = set(pose) - {"position", "rotation"}
    if extra:
        raise HyrecroError(f"invalid pose: unknown key(s) {sorted(extra)}")
    return json.dumps({"position": position, "rotation": rotation})


def plan(
    robot: Robot,
    scene: Scene,
    start: Pose,
    goal: Pose,
    seed: Optional[int] = None,
    iterations: Optional[int] = None,
    approach: Optional[float] = None,
) -> Dict[str, Any]:
    """A motion of foot B from pose ``start`` to pose ``goal`` (in {A},
    foot A fixed) among the scene's beams, by the joint-space planner of
    ``hyrecro plan --from … --to …``: the dict of plan.json."""
    text = _hyrecro.plan(
        robot._inner,
        scene._inner,
        _pose_json(start),
        _pose_json(goal),
        seed=seed,
        iterations=iterations,
        approach=approach,
    )
    return json.loads(text)


def climb(
    robot: Robot,
    structure: PathOrText,
    goal: Optional[str] = None,
    spacing: Optional[float] = None,
    yaw_step: Optional[float] = None,
    samples: Optional[int] = None,
    max_steps: Optional[int] = None,
    seed: Optional[int] = None,
    proof_boxes: Optional[int] = None,
    gravity: Optional[Sequence[float]] = None,
) -> Dict[str, Any]:
    """A climb of a structure file (a path, or TOML text), as ``hyrecro
    climb`` plans it: the dict of climb.json. Each option as its flag of
    ``hyrecro climb``, ``None`` taking the same default. ``goal`` as ``--goal``;
    ``gravity`` (m/s², world frame) as ``--gravity``: ``None`` keeps the
    file's, ``(0, 0, 0)`` plans the geometry alone (``--no-gravity``)."""
    text, origin = _read(structure)
    return json.loads(
        _hyrecro.climb(
            robot._inner,
            text,
            origin,
            goal=goal,
            spacing=spacing,
            yaw_step=yaw_step,
            samples=samples,
            max_steps=max_steps,
            seed=seed,
            proof_boxes=proof_boxes,
            gravity=None if gravity is None else [float(x) for x in gravity],
        )
    )
