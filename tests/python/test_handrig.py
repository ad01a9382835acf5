"""The Python module against the handrig command on the same scan: the same landmarks, the same
model, errors as exceptions carrying the C++ message, and imports from the build tree and from an
installed prefix."""
import json
import os
import pathlib
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import handrig
from conftest import handrig_cli

README_COMMAND = ("import handrig; "
                  "print(handrig.find_landmarks(handrig.load_mesh('hand.ply'))['joints']['wrist'])")


def assert_same_landmarks(lm, report):
    """find_landmarks' dict against a report of `handrig rig --report` (the same numbers, unrounded)."""
    assert list(lm["joints"]) == list(report["joints"])  # the 25 WebXR names, in WebXR order
    assert len(lm["joints"]) == 25
    for name, p in report["joints"].items():
        np.testing.assert_array_equal(lm["joints"][name], p, err_msg=name)
    np.testing.assert_array_equal(lm["joint_positions"], np.array(list(report["joints"].values())))
    for finger, f in report["fingers"].items():
        np.testing.assert_array_equal(lm["tips"][finger], f["tip"], err_msg=finger)
        np.testing.assert_array_equal(lm["roots"][finger], f["roots"], err_msg=finger)
    assert lm["hand"] == report["hand"]
    assert lm["units"] == report["units"]
    assert lm["device"] == report["device"]
    assert lm["measurements_mm"] == pytest.approx(report["measurements_mm"], abs=0, rel=1e-12)
    assert lm["sources"] == report["joint_sources"]
    assert {j: round(u, 1) for j, u in lm["uncertainty_mm"].items()} == report["joint_uncertainty_mm"]


def test_load_mesh_reads_what_the_cli_read(scan):
    m = handrig.load_mesh(scan["ply"])
    mesh = scan["report"]["mesh"]
    assert m["positions"].dtype == np.float32 and m["positions"].shape == (mesh["vertices"], 3)
    assert m["triangles"].dtype == np.uint32 and m["triangles"].shape == (mesh["triangles"], 3)
    assert m["format"] == mesh["format"]
    assert int(m["triangles"].max()) == mesh["vertices"] - 1
    assert np.isfinite(m["positions"]).all()


def test_landmarks_equal_the_cli_report(scan):
    lm = handrig.find_landmarks(handrig.load_mesh(scan["ply"]))
    assert_same_landmarks(lm, scan["report"])
    assert lm["validation_messages"] == []  # the suite runs under HANDRIG_VALIDATION=1
    assert lm["hand"] == "right" and lm["units"] == "mm"  # what the generator made
    assert lm["to_paper_frame"].shape == (4, 4)
    np.testing.assert_allclose(lm["to_paper_frame"].ravel(), np.array(scan["report"]["to_paper_frame"]).ravel(),
                               rtol=0, atol=1e-12)


def test_cpu_device_equals_the_cli_on_the_cpu(scan, tmp_path):
    report = tmp_path / "cpu.json"
    handrig_cli("--device", "cpu", "rig", scan["ply"], "--report", report)
    lm = handrig.find_landmarks(handrig.load_mesh(scan["ply"]), device="cpu")
    assert lm["device"] == "cpu"
    assert_same_landmarks(lm, json.loads(report.read_text()))


def test_arrays_of_other_dtypes_a_path_and_a_dict_give_the_same_landmarks(scan):
    m = handrig.load_mesh(scan["ply"])
    a = handrig.find_landmarks(m)
    b = handrig.find_landmarks(m["positions"].astype(np.float64), triangles=m["triangles"].astype(np.int64))
    c = handrig.find_landmarks(str(scan["ply"]))
    d = handrig.find_landmarks(np.asfortranarray(m["positions"]), m["triangles"].astype(np.int32))
    for other in (b, c, d):
        np.testing.assert_array_equal(other["joint_positions"], a["joint_positions"])


def test_calls_from_threads_share_a_device_and_agree(scan):
    m = handrig.load_mesh(scan["ply"])
    with ThreadPoolExecutor(3) as pool:  # the GIL is released during the work; one call at a time per device
        results = list(pool.map(lambda dev: handrig.find_landmarks(m, device=dev), ["auto", "cpu", "auto", "cpu"]))
    cli = np.array(list(scan["report"]["joints"].values()))
    for r in results[0::2]:  # on the CLI's device: the CLI's joints
        assert r["device"] == scan["report"]["device"]
        np.testing.assert_array_equal(r["joint_positions"], cli)
    assert results[1]["device"] == results[3]["device"] == "cpu"
    np.testing.assert_array_equal(results[1]["joint_positions"], results[3]["joint_positions"])


def test_keypoints_in_the_21_order(scan):
    lm = handrig.find_landmarks(handrig.load_mesh(scan["ply"]), keypoints="21")
    k = lm["keypoints"]
    assert k["convention"] == "21" and len(k["names"]) == 21 and k["points"].shape == (21, 3)
    np.testing.assert_array_equal(k["points"][0], lm["joints"]["wrist"])
    np.testing.assert_array_equal(k["points"][20], lm["joints"]["pinky-finger-tip"])


def test_rig_writes_the_model_the_cli_writes(scan, tmp_path):
    out = tmp_path / "hand.glb"
    report = tmp_path / "hand-report.json"
    r = handrig.rig(handrig.load_mesh(scan["ply"]), out, report=report)
    assert r["written"] == [str(out), str(report)]
    assert r["validation_messages"] == []
    assert_same_landmarks(r["landmarks"], scan["report"])
    mine, cli = handrig.read_model(out), handrig.read_model(scan["model"])
    assert mine["joint_names"] == list(scan["report"]["joints"])
    assert mine["file"]["draco"] and mine["file"]["file_bytes"] == out.stat().st_size == r["model"]["file_bytes"]
    n = r["model"]["vertices"]
    assert mine["positions"].shape == cli["positions"].shape == (n, 3)
    assert mine["triangles"].shape == (r["model"]["triangles"], 3) and int(mine["triangles"].max()) < n
    assert mine["joints"].dtype == np.uint16 and mine["joints"].shape == (n, 4) and int(mine["joints"].max()) < 25
    # Weights sum to 1 (within the Draco quantisation of the reader's tolerance, 1e-2).
    np.testing.assert_allclose(mine["weights"].sum(axis=1), 1.0, rtol=0, atol=1e-2)
    assert (mine["weights"] >= 0).all()
    # The same model as the CLI's: mesh, skin, skeleton, and extras but for the time taken.
    np.testing.assert_array_equal(mine["positions"], cli["positions"])
    np.testing.assert_array_equal(mine["weights"], cli["weights"])
    np.testing.assert_array_equal(mine["rest_positions"], cli["rest_positions"])
    timeless = lambda extras: {k: v for k, v in extras.items() if k not in ("timings_ms", "device_ms", "peak_rss_mb")}
    assert timeless(mine["extras"]) == timeless(cli["extras"])
    assert mine["extras"]["joints"] == scan["report"]["joints"] and mine["extras"]["source"] == "hand.ply"
    assert mine["name"] == cli["name"] == "hand"
    # The rest pose composed from the local transforms is where the inverse bind matrices put it.
    for j in range(25):
        bind = np.linalg.inv(mine["inverse_bind_matrices"][j])
        np.testing.assert_allclose(bind[:3, 3], mine["rest_positions"][j], rtol=0, atol=1e-6)
    assert mine["parents"][0] == -1 and (mine["parents"][1:] >= 0).all()  # nested: the wrist is the root


def test_rig_without_draco_keeps_the_skin(scan, tmp_path):
    out = tmp_path / "plain.glb"
    m = handrig.load_mesh(scan["ply"])
    r = handrig.rig(m["positions"], out, triangles=m["triangles"], compression="none", device="cpu", name="scan-7")
    plain = handrig.read_model(out)
    assert not plain["file"]["draco"] and r["model"]["draco"] is False
    assert len(plain["joint_names"]) == 25
    np.testing.assert_allclose(plain["weights"].sum(axis=1), 1.0, rtol=0, atol=1e-6)
    assert plain["positions"].shape == m["positions"].shape  # full resolution: every scan vertex
    assert plain["triangles"].shape == m["triangles"].shape
    assert plain["extras"]["source"] == "scan-7" and plain["name"] == "scan-7"


def sphere(n=80, radius=50.0):
    """A UV sphere (radius in mm): a closed surface that is no hand."""
    theta, phi = np.meshgrid(np.linspace(0.05, np.pi - 0.05, n), np.linspace(0, 2 * np.pi, n, endpoint=False),
                             indexing="ij")
    p = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1).reshape(-1, 3)
    tris = []
    for i in range(n - 1):
        for j in range(n):
            a, b, c, d = i * n + j, i * n + (j + 1) % n, (i + 1) * n + j, (i + 1) * n + (j + 1) % n
            tris += [(a, c, b), (b, c, d)]
    return (p * radius).astype(np.float32), np.array(tris, dtype=np.uint32)


def test_errors_are_exceptions_with_the_cpp_message(scan, tmp_path):
    m = handrig.load_mesh(scan["ply"])
    p, t = m["positions"], m["triangles"]
    with pytest.raises(handrig.FormatError, match="missing.ply"):
        handrig.load_mesh(tmp_path / "missing.ply")
    junk = tmp_path / "junk.ply"
    junk.write_bytes(b"ply\nformat nonsense 1.0\nend_header\n")
    with pytest.raises(handrig.FormatError, match="junk.ply"):
        handrig.load_mesh(junk)
    bad = p.copy()
    bad[7, 1] = np.nan
    with pytest.raises(handrig.FormatError, match="7"):
        handrig.find_landmarks(bad, t)
    with pytest.raises(ValueError, match=r"positions: expected an \(N, 3\) array, got shape \(%d, 2\)" % len(p)):
        handrig.find_landmarks(p[:, :2], t)
    with pytest.raises(ValueError, match=r"triangles: expected an \(N, 3\) array"):
        handrig.find_landmarks(p, t.ravel())
    with pytest.raises(TypeError, match="positions: expected a float array, got dtype <U"):
        handrig.find_landmarks(p.astype(str), t)
    with pytest.raises(TypeError, match="triangles: expected an integer array, got dtype float32"):
        handrig.find_landmarks(p, t.astype(np.float32))
    with pytest.raises(ValueError, match="index -1 in triangle 0"):
        handrig.find_landmarks(p, np.vstack([[[-1, 0, 1]], t.astype(np.int64)]))
    with pytest.raises(handrig.FormatError, match="triangle"):
        handrig.find_landmarks(p, np.vstack([[[0, 1, len(p)]], t]))
    with pytest.raises(ValueError, match="needs \"positions\""):
        handrig.find_landmarks({"positions": p})
    with pytest.raises(TypeError, match="triangles"):
        handrig.find_landmarks(p)
    with pytest.raises(handrig.HandError, match="no triangles"):
        handrig.find_landmarks(p, np.zeros((0, 3), np.uint32))
    with pytest.raises(handrig.HandError, match="does not look like a hand"):
        handrig.find_landmarks(*sphere())
    with pytest.raises(handrig.HandError, match="at least 2000"):
        handrig.find_landmarks(*sphere(20))
    with pytest.raises(handrig.ModelError, match="hand.ply"):
        handrig.read_model(scan["ply"])
    with pytest.raises(ValueError, match="mode=\"fast\" is unknown: expected one of default, paper"):
        handrig.find_landmarks(m, mode="fast")
    with pytest.raises(handrig.DeviceError, match="no Vulkan device matches 'no-such-device'"):
        handrig.find_landmarks(m, device="no-such-device")
    with pytest.raises(OSError, match="no-such-folder"):
        handrig.rig(m, tmp_path / "no-such-folder" / "hand.glb", device="cpu")
    assert not (tmp_path / "no-such-folder").exists()
    # The process is intact after all of them.
    assert handrig.find_landmarks(m)["hand"] == "right"


def run_readme_command(cwd, pythonpath):
    env = dict(os.environ, PYTHONPATH=str(pythonpath))
    r = subprocess.run([sys.executable, "-c", README_COMMAND + "; print(handrig.__file__)"], cwd=cwd, env=env,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    wrist, module = r.stdout.strip().rsplit("\n", 1)
    return np.array(wrist.strip("[] ").split(), dtype=float), pathlib.Path(module)


def test_readme_command_from_the_build_tree(scan):
    build_python = pathlib.Path(os.environ["HANDRIG_BUILD_DIR"]) / "python"
    wrist, module = run_readme_command(scan["dir"], build_python)
    assert module.parent == build_python
    np.testing.assert_allclose(wrist, scan["report"]["joints"]["wrist"], rtol=1e-6)


def test_installed_package_imports_outside_the_build_tree(scan, tmp_path):
    prefix = tmp_path / "prefix"
    r = subprocess.run(["cmake", "--install", os.environ["HANDRIG_BUILD_DIR"], "--component", "python", "--prefix",
                        str(prefix)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    installed = list(prefix.rglob("handrig*.so"))
    assert len(installed) == 1
    site = installed[0].parent
    v = sys.version_info
    assert site.relative_to(prefix) == pathlib.Path(f"lib/python{v.major}.{v.minor}/site-packages")
    wrist, module = run_readme_command(scan["dir"], site)
    assert module == installed[0]
    np.testing.assert_allclose(wrist, scan["report"]["joints"]["wrist"], rtol=1e-6)
