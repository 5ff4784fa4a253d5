"""The Python module against the command line and the model: the table of
``compute`` equals the CLI's nodes.parquet, the numpy masks equal the
table, fk(ik(...)) reproduces the pose, bad input raises with the key's
name, the GIL is released, progress is reported, plans and climbs are the
CLI's JSON, and a workspace is logged to Rerun.

The CLI is ``$HYRECRO_BIN``, else ``target/release/hyrecro`` of the
checkout (``cargo build --release`` first).
"""

import json
import math
import os
import random
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import hyrecro

ROOT = Path(__file__).resolve().parents[3]
BIN = os.environ.get("HYRECRO_BIN", str(ROOT / "target" / "release" / "hyrecro"))


def cli(*args):
    subprocess.run([BIN, *args], check=True, capture_output=True)


@pytest.fixture(scope="module")
def robot():
    return hyrecro.Robot.default()


@pytest.mark.parametrize("example", [1, 2])
def test_the_table_equals_the_clis_nodes_parquet(tmp_path, robot, example):
    cli("workspace", "--example", str(example), "--quiet", "--out", str(tmp_path))
    ws = hyrecro.compute(robot, hyrecro.Scene.example(example))
    table = ws.nodes()
    on_disk = pq.read_table(tmp_path / "nodes.parquet")
    assert table.schema.equals(on_disk.schema, check_metadata=False)
    assert table.num_rows == on_disk.num_rows > 0
    assert table.equals(on_disk)
    summary = ws.summary()
    from_cli = json.loads((tmp_path / "summary.json").read_text())
    for key in ("branches", "grid", "method", "samples", "seed"):
        assert summary[key] == from_cli[key], key


@pytest.mark.parametrize("example", [1, 2])
def test_the_numpy_masks_equal_the_table(robot, example):
    ws = hyrecro.compute(robot, hyrecro.Scene.example(example), grid=(61, 41))
    table = ws.nodes().to_pydict()
    ix, iy = np.array(table["ix"]), np.array(table["iy"])
    s1, s2 = np.array(table["sigma1"]), np.array(table["sigma2"])
    assert ws.shape == (61, 41)
    for branch in ws.branches:
        rows = (s1 == branch[0]) & (s2 == branch[1])
        assert rows.sum() == 61 * 41
        for kind in ("reachable", "boundary", "barrier"):
            expected = np.zeros(ws.shape, dtype=bool)
            expected[ix[rows], iy[rows]] = np.array(table[kind])[rows]
            got = getattr(ws, kind)(branch)
            assert got.dtype == bool and got.shape == ws.shape
            assert (got == expected).all(), (branch, kind)
        labels = np.array([c or 0 for c in table["component"]], dtype=np.uint32)
        expected = np.zeros(ws.shape, dtype=np.uint32)
        expected[ix[rows], iy[rows]] = labels[rows]
        assert (ws.component(branch) == expected).all()
        assert ws.reachable(branch).sum() > 0


def random_posture(rng):
    deg = lambda: rng.uniform(-80.0, 80.0)
    return {
        "phi1_a": deg(), "phi2_a": deg(), "psi_a": rng.uniform(40.0, 60.0),
        "theta_a": rng.uniform(-170.0, 170.0),
        "phi1_b": deg(), "phi2_b": deg(), "psi_b": rng.uniform(40.0, 60.0),
        "theta_b": rng.uniform(-170.0, 170.0),
    }


def test_fk_of_ik_reproduces_the_pose(robot):
    rng = random.Random(7)
    for _ in range(200):
        q = random_posture(rng)
        pose = hyrecro.fk(robot, q)
        sigma1 = 1 if math.sin(math.radians(q["theta_a"] - q["theta_b"])) > 0 else -1
        sigma2 = 1 if math.cos(math.radians(q["theta_a"])) > 0 else -1
        decision = {"phi1_b": q["phi1_b"], "psi_b": q["psi_b"],
                    "alpha_b": q["phi1_b"] + q["phi2_b"]}
        back = hyrecro.ik(robot, pose, (sigma1, sigma2), decision)
        again = hyrecro.fk(robot, back)
        assert np.allclose(again["position"], pose["position"], atol=1e-9)
        assert np.allclose(again["rotation"], pose["rotation"], atol=1e-9)
        for k, v in q.items():
            assert math.isclose(math.remainder(back[k] - v, 360.0) if "psi" not in k else back[k] - v,
                                0.0, abs_tol=1e-7), (k, back[k], v)


def test_bad_input_raises_with_the_keys_name(tmp_path):
    text = (ROOT / "assets" / "robot" / "icinco2016.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("t = 15.6", "t = -3.0"))
    with pytest.raises(hyrecro.HyrecroError, match="geometry.t"):
        hyrecro.Robot.from_toml(bad)
    with pytest.raises(hyrecro.HyrecroError, match="geometry.t"):
        hyrecro.Robot.from_toml(str(bad))
    assert issubclass(hyrecro.HyrecroError, ValueError)
    robot, scene = hyrecro.Robot.default(), hyrecro.Scene.example(1)
    with pytest.raises(hyrecro.HyrecroError, match="method"):
        hyrecro.compute(robot, scene, method="guess")
    with pytest.raises(hyrecro.HyrecroError, match="grid"):
        hyrecro.compute(robot, scene, grid=(10, 10, 10))
    pose = {"position": [0.0, 50.0, 0.0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 2]]}
    with pytest.raises(hyrecro.HyrecroError, match="orthonormal"):
        hyrecro.ik(robot, pose, (1, 1), {"phi1_b": 0.0, "psi_b": 50.0})
    with pytest.raises(hyrecro.HyrecroError, match="phi1_a"):
        hyrecro.fk(robot, {"phi2_a": 0.0})


def test_the_gil_is_released_during_compute(robot):
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    time.sleep(0.02)
    start = time.perf_counter()
    ws = hyrecro.compute(robot, hyrecro.Scene.example(2), method="monte-carlo", samples=300)
    end = time.perf_counter()
    stop.set()
    thread.join()
    during = [t for t in ticks if start < t < end]
    assert end - start > 0.2, "the computation is long enough to tell"
    # The thread ran all along (with the GIL held it would not tick at all;
    # free, it ticks about once a millisecond).
    assert len(during) >= 0.05 * (end - start) * 1000, (len(during), end - start)
    assert ws.reachable(ws.branches[0]).any()


def test_progress_reaches_the_total(robot):
    calls = []
    hyrecro.compute(robot, hyrecro.Scene.example(1), grid=(81, 51),
                    progress=lambda done, total: calls.append((done, total)))
    assert calls, "called"
    dones = [d for d, _ in calls]
    assert dones == sorted(dones) or all(t > 0 for _, t in calls)
    assert calls[-1][0] == calls[-1][1] > 0

    def fails(done, total):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        hyrecro.compute(robot, hyrecro.Scene.example(1), grid=(21, 21), progress=fails)


def test_progress_as_a_tqdm_bar(robot, capsys):
    pytest.importorskip("tqdm")
    hyrecro.compute(robot, hyrecro.Scene.example(1), grid=(41, 41), progress=True)
    assert "pair" in capsys.readouterr().err
    with pytest.raises(hyrecro.HyrecroError, match="progress"):
        hyrecro.compute(robot, hyrecro.Scene.example(1), grid=(21, 21), progress=3)


def test_a_plan_between_two_poses_is_the_clis(tmp_path, robot):
    scene = hyrecro.Scene.example(1)
    ws = hyrecro.compute(robot, scene)
    table = ws.nodes().to_pydict()
    start_q = goal_q = None
    rows = [i for i, r in enumerate(table["reachable"]) if r and table["component"][i] == 1
            and table["sigma2"][i] == ws.branches[0][1]]
    a, b = rows[len(rows) // 4], rows[3 * len(rows) // 4]
    poses = []
    for i in (a, b):
        q = hyrecro.ik(robot, {"position": [table["px"][i], table["py"][i], table["pz"][i]],
                               "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
                       ws.branches[0], {"phi1_b": table["phi1_b"][i], "psi_b": table["psi_b"][i],
                                        "alpha_b": table["alpha_b"][i]})
        poses.append(hyrecro.fk(robot, q))
    # The goal turned off the slice's orientation (φ2B + 5°): no layer holds
    # both, and the command line plans in the joint space too.
    q["phi2_b"] += 5.0
    poses[1] = hyrecro.fk(robot, q)
    plan = hyrecro.plan(robot, scene, poses[0], poses[1], seed=3)
    assert plan["status"] == "found", plan.get("reason")
    first, last = plan["steps"][0], plan["steps"][-1]
    assert np.allclose(hyrecro.fk(robot, first["posture"])["position"], poses[0]["position"], atol=1e-6)
    assert np.allclose(hyrecro.fk(robot, last["posture"])["position"], poses[1]["position"], atol=1e-6)
    fmt = lambda p: "{:.17g},{:.17g},{:.17g}@m={}".format(
        *p["position"], ",".join("{:.17g}".format(v) for row in p["rotation"] for v in row))
    out = tmp_path / "plan.json"
    cli("plan", "--example", "1", "--quiet", "--seed", "3", f"--from={fmt(poses[0])}",
        f"--to={fmt(poses[1])}", "--out", str(out), "--save", str(tmp_path / "plan.rrd"))
    from_cli = json.loads(out.read_text())
    assert from_cli["status"] == "found"
    assert from_cli["steps"] == plan["steps"]
    assert {s["planner"] for s in plan["steps"]} == {"joint"}


def test_a_climb_is_the_clis(tmp_path, robot):
    structure = ROOT / "assets" / "structures" / "example2.toml"
    climb = hyrecro.climb(robot, structure, gravity=(0, 0, 0))
    out = tmp_path / "climb.json"
    cli("climb", "--no-gravity", "--structure", str(structure), "--quiet",
        "--out", str(out), "--save", str(tmp_path / "climb.rrd"))
    from_cli = json.loads(out.read_text())
    assert climb["status"] == from_cli["status"] == "found"
    for key in ("footholds", "footholds_tried", "motions_planned", "structure"):
        assert climb[key] == from_cli[key], key
    assert climb["steps"] == from_cli["steps"]


def test_a_climb_takes_the_files_gravity_unless_told(robot):
    structure = ROOT / "assets" / "structures" / "example2.toml"
    # The file states the Earth's gravity: the shipped robot cannot hold
    # its start stance, and the error says that gravity is the reason.
    with pytest.raises(hyrecro.HyrecroError, match="climb.start.*gravity"):
        hyrecro.climb(robot, structure)
    with pytest.raises(hyrecro.HyrecroError, match="gravity"):
        hyrecro.climb(robot, structure, gravity=(0, float("nan"), 0))
    assert hyrecro.climb(robot, structure, gravity=(0, 0, 0))["gravity"] is None


def test_a_workspace_is_logged_to_rerun(tmp_path, robot):
    rr = pytest.importorskip("rerun")
    import hyrecro.viewer

    ws = hyrecro.compute(robot, hyrecro.Scene.example(1), grid=(41, 41))
    path = tmp_path / "ws.rrd"
    rec = rr.RecordingStream("hyrecro-test")
    rec.save(str(path))
    hyrecro.viewer.log_workspace(ws, recording=rec)
    rec.flush()
    del rec
    subprocess.run(["python3", "-m", "rerun", "rrd", "verify", str(path)], check=True)
    assert path.stat().st_size > 1000


def test_the_notebook_runs(tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("pandas")
    pytest.importorskip("matplotlib")
    nb = nbformat.read(ROOT / "examples" / "notebook.ipynb", as_version=4)
    nbclient.NotebookClient(nb, timeout=600, resources={"metadata": {"path": str(tmp_path)}}).execute()
    assert (tmp_path / "workspace.rrd").stat().st_size > 1000
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert any(o.get("output_type") == "display_data" for o in outputs), "a figure"
