"""Type stubs of the extension module `hyrecro._hyrecro` (the package
`hyrecro` wraps it; use that). JSON text in and out: postures in degrees
and cm, poses as {"position": [...], "rotation": rows}."""

from typing import Any, Callable, List, Optional, Tuple

__version__: str

class HyrecroError(ValueError):
    """Bad input (the message names the field) or a failed computation."""

class Robot:
    @staticmethod
    def default() -> Robot: ...
    @staticmethod
    def from_toml_text(text: str, origin: str) -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def origin(self) -> str: ...
    @property
    def toml(self) -> str: ...

class Scene:
    @staticmethod
    def example(n: int) -> Scene: ...
    @staticmethod
    def from_toml_text(text: str, origin: str) -> Scene: ...
    @property
    def name(self) -> str: ...
    @property
    def grid(self) -> Tuple[int, int, int, int]: ...

class NodeStream:
    def __arrow_c_stream__(self, requested_schema: Optional[object] = None) -> object: ...

class Workspace:
    def node_stream(self) -> NodeStream: ...
    def summary_json(self) -> str: ...
    def branches(self) -> List[Tuple[int, int]]: ...
    def dims(self) -> Tuple[int, int, int, int]: ...
    def mask(self, b: int, kind: str) -> bytes: ...
    def components(self, b: int) -> bytes: ...
    @property
    def engine_seconds(self) -> float: ...
    def report(self) -> str: ...

def compute(
    robot: Robot,
    scene: Scene,
    method: Optional[str] = None,
    grid: Optional[List[int]] = None,
    seed: Optional[int] = None,
    samples: Optional[int] = None,
    structure: bool = True,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Workspace: ...
def fk(robot: Robot, posture: str) -> str: ...
def ik(robot: Robot, pose: str, sigma2: int, decision: str, sigma1: Optional[int] = None) -> str: ...
def plan(
    robot: Robot,
    scene: Scene,
    start: str,
    goal: str,
    seed: Optional[int] = None,
    iterations: Optional[int] = None,
    approach: float = 1.0,
) -> str: ...
def climb(
    robot: Robot,
    structure: str,
    origin: str,
    goal: Optional[str] = None,
    spacing: float = 5.0,
    yaw_step: float = 90.0,
    samples: int = 500,
    max_steps: int = 16,
    seed: int = 1,
    proof_boxes: int = 300,
) -> str: ...
