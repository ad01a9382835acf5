"""Shared fixtures: one small generated scan, and what the handrig command makes of it."""
import json
import os
import subprocess

import pytest


def handrig_cli(*args):
    """Runs the handrig command (the build's, passed by run_pytest.sh); returns its output."""
    r = subprocess.run([os.environ["HANDRIG_BIN"], *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout + r.stderr


@pytest.fixture(scope="session")
def scan(tmp_path_factory):
    """A generated right hand (20k vertices; seed 3 as the Blender test's) and the CLI's report and
    model of it: {'dir', 'ply', 'report' (parsed), 'model'}."""
    d = tmp_path_factory.mktemp("scan")
    ply, report, model = d / "hand.ply", d / "hand-report.json", d / "hand.glb"
    handrig_cli("generate", "-o", ply, "--vertices", 20000, "--seed", 3)
    handrig_cli("rig", ply, "-o", model, "--report", report)
    return {"dir": d, "ply": ply, "report": json.loads(report.read_text()), "model": model}
