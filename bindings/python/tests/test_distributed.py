"""ocean_nav.distributed on a local Ray with 2 workers: a sharded evaluation writes exactly the
files of the single run (tables, JSON, CSV, trajectories, GeoJSON, pictures: byte for byte), and
training episodes flown by Ray workers give the same model and replay as a local run, with 1 and
2 workers. Each Ray start is bounded (the driver's own watchdog and the subprocess timeouts)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ocean_nav import distributed

ROOT = Path(__file__).resolve().parents[3]
TIMEOUT_S = 300


def _binary(name):
    try:
        return distributed.find_binary(name)
    except FileNotFoundError as e:
        pytest.skip(str(e))


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "bindings" / "python"), env.get("PYTHONPATH", "")])
    return env


def _tree(path: Path):
    return {p.relative_to(path).as_posix(): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def test_ranges_and_argument_stripping():
    assert distributed.split_range(7, 3) == [(0, 3), (3, 5), (5, 7)]
    assert distributed.split_range(2, 8) == [(0, 1), (1, 2)]
    assert distributed.split_range(5, 1) == [(0, 5)]
    stripped = distributed._strip(["--threads", "4", "--quiet", "--trials=3", "--threads=2", "--seed", "1"], {"--threads": True, "--quiet": False})
    assert stripped == ["--trials=3", "--seed", "1"]


def test_a_sharded_evaluation_is_the_single_run_bit_for_bit(tmp_path):
    pytest.importorskip("ray")
    binary = _binary("ocean-nav")
    args = [
        "--patterns", "vortex", "--trials", "2", "--real", "shelf", "--real-trials", "1",
        "--methods", "policy,time-optimal,straight", "--pictures", "1", "--seed", "11",
    ]  # fmt: skip
    single, sharded = tmp_path / "single", tmp_path / "sharded"
    done = subprocess.run([binary, "eval", "--quiet", "--threads", "2", *args, "--out", str(single)], capture_output=True, timeout=TIMEOUT_S, cwd=ROOT)
    assert done.returncode == 0, done.stderr.decode()
    timings = tmp_path / "timings.json"
    driver = [sys.executable, "-m", "ocean_nav.distributed", "eval", "--workers", "2", "--shards", "3", "--timings", str(timings)]
    done = subprocess.run([*driver, "--", *args, "--out", str(sharded)], capture_output=True, timeout=TIMEOUT_S, cwd=ROOT, env=_env())
    assert done.returncode == 0, done.stderr.decode()
    t = json.loads(timings.read_text())
    assert (t["units"], t["shards"], t["cpus"]) == (5, 3, 2)
    a, b = _tree(single), _tree(sharded)
    assert sorted(a) == sorted(b)
    assert {"tables.md", "results.json", "trials.csv", "trajectories/shelf_south/trial0.geojson", "pictures/vortex_trial0.png"} <= set(a)
    different = [name for name in a if a[name] != b[name]]
    assert not different, f"sharded outputs differ from the single run: {different}"
    # The merge printed the single run's tables.
    assert a["tables.md"].decode() in done.stdout.decode()


def test_training_episodes_on_ray_do_not_depend_on_the_workers(tmp_path):
    pytest.importorskip("ray")
    binary = _binary("ocean-nav-train")
    base = [binary, "train", "--preset", "tiny", "--seed", "5", "--rounds", "1", "--quiet"]

    def train(name, runner=None):
        run_dir = tmp_path / name
        extra = ["--episode-runner", runner] if runner else []
        done = subprocess.run(
            [*base, "--output", str(run_dir / "p.onnx"), "--run-dir", str(run_dir), *extra],
            capture_output=True,
            timeout=TIMEOUT_S,
            env=_env(),
        )
        assert done.returncode == 0, done.stderr.decode()
        checkpoint = run_dir / "checkpoint"
        logs = [json.loads(line) for line in (run_dir / "train_log.jsonl").read_text().splitlines()]
        for log in logs:
            log.pop("elapsed_s")
        return (checkpoint / "params.safetensors").read_bytes(), (checkpoint / "episodes.jsonl").read_bytes(), logs

    local = train("local")
    runner = f"{sys.executable} -m ocean_nav.distributed episode-runner --workers"
    one = train("ray1", f"{runner} 1")
    two = train("ray2", f"{runner} 2")
    assert local[2][0]["guide_episodes"] == 2 and local[2][1]["policy_episodes"] == 2
    for name, run in (("1 worker", one), ("2 workers", two)):
        assert run[0] == local[0], f"weights and Adam state with {name} differ from the local run"
        assert run[1] == local[1], f"replay episodes with {name} differ from the local run"
        assert run[2] == local[2], f"round logs with {name} differ from the local run"
