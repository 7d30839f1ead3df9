"""The iCub replay: scene, IK, speed tracking, exports, rerun recording, headless render, legibility."""

import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from kinegen.data.preprocessing import Preprocessing
from kinegen.errors import KinegenError
from kinegen.robot import icub
from kinegen.robot.export import read_csv, write_csv, write_npz
from kinegen.robot.ik import GlassIK
from kinegen.robot.legibility import chain_only_profile, legibility_summary, observed_profile
from kinegen.robot.path import time_profile
from kinegen.robot.replay import relative_rmse, replay
from kinegen.robot.scene import build_scene
from tests.conftest import STUDY

CONF = Path(__file__).resolve().parents[1] / "conf" / "robot" / "icub.yaml"
FS = 22.0


def robot_cfg(**overrides):
    cfg = OmegaConf.load(CONF)
    OmegaConf.update(cfg, "render.control_rate", cfg.control_rate)
    for key, value in overrides.items():
        OmegaConf.update(cfg, key, value)
    return cfg


@pytest.fixture(scope="module")
def cfg():
    return robot_cfg()


@pytest.fixture(scope="module")
def scene(cfg):
    return build_scene(cfg, filled=True)


def min_jerk_profile(duration: float = 2.0, peak: float = 0.6) -> np.ndarray:
    t = np.arange(0.0, duration, 1 / FS) / duration
    v = 30 * t ** 2 * (1 - t) ** 2 * peak / 1.875
    return v[v >= 0.05 * v.max()]


def trapezoid_profile(duration: float = 2.0, peak: float = 0.5, ramp: float = 0.5) -> np.ndarray:
    t = np.arange(0.0, duration, 1 / FS)
    v = peak * np.clip(np.minimum(t, duration - t) / ramp, 0, 1)
    return v[v >= 0.05 * v.max()]


def test_urdf_is_fixed_for_mujoco_and_meshes_come_from_the_package(cfg):
    text = icub.urdf_text(cfg.model)
    assert "package://" not in text and 'fusestatic="false"' in text and 'discardvisual="false"' in text
    meshes = [m for m in set(__import__("re").findall(r'<mesh[^>]*filename="([^"]+)"', text))]
    assert meshes and all(Path(m).is_file() and "site-packages" in m or "share/iCub" in m for m in meshes)
    tracked = subprocess.run(["git", "ls-files", "*.stl", "*.dae", "*.STL"], capture_output=True, text=True,
                             cwd=Path(__file__).parents[1]).stdout
    assert tracked == ""  # the meshes (CC BY-SA) are never committed
    with pytest.raises(KinegenError, match="unknown iCub model"):
        icub.urdf_path("iCubNowhere")


def test_scene_compiles_with_robot_setup_and_a_full_glass(scene, cfg):
    m = scene.model
    d = mujoco.MjData(m)
    d.qpos[:] = scene.home
    mujoco.mj_kinematics(m, d)
    names = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(m.ngeom)}
    assert {"floor", "table", "scale", "glass_wall", "water"} <= names
    assert sum(n.startswith("shelf_") and "board" in n for n in names if n) == 4  # 2 shelves x 2 levels
    assert len(scene.places) == 9 and m.nmesh > 30 and m.njnt == 32
    # the home pose respects every limit (the URDF's zero pose does not: elbows start at 15 deg)
    lo, hi = m.jnt_range[:, 0], m.jnt_range[:, 1]
    assert np.all((scene.home >= lo) & (scene.home <= hi))
    assert not (lo[m.joint("r_elbow").id] <= 0 <= hi[m.joint("r_elbow").id])
    # the floor level is measured: the lowest robot vertex touches z = 0
    assert icub.lowest_point(m, d) == pytest.approx(0.0, abs=1e-6)
    assert 0.55 < scene.floor_offset < 0.7
    dry = build_scene(cfg, filled=False).model
    assert mujoco.mj_name2id(dry, mujoco.mjtObj.mjOBJ_GEOM, "water") == -1


def test_ik_reaches_every_place_within_1_mm_and_refuses_the_unreachable(scene, cfg):
    ik = GlassIK(scene, cfg.ik)
    for name, place in scene.places.items():
        ik.reset()
        q = ik.reach(place.centre)
        assert np.linalg.norm(ik.glass_position() - place.centre) < 1e-3, name
        lo, hi = scene.model.jnt_range[:, 0], scene.model.jnt_range[:, 1]
        assert np.all((q >= lo - 1e-6) & (q <= hi + 1e-6))
    # joints outside the arm and torso never move
    frozen = np.setdiff1d(np.arange(scene.model.nq), scene.qpos_indices)
    assert np.allclose(q[frozen], scene.home[frozen])
    ik.reset()
    with pytest.raises(KinegenError, match="unreachable.*mm away"):
        ik.reach(np.array([0.9, -0.1, 0.7]))


@pytest.mark.parametrize("make,start,goal", [(min_jerk_profile, "A-lower-left", "scale"),
                                             (trapezoid_profile, "scale", "B-upper-right")])
def test_known_profiles_replay_with_the_target_speed(scene, cfg, make, start, goal):
    profile = make()
    rp = replay(scene, cfg, profile, FS, start, goal)
    s = rp.summary
    assert s["speed_rel_rmse"] <= 0.05, s
    assert s["tracking_error_max_mm"] < 3.0
    assert s["shelf_clearance_m"] >= 0
    assert len(rp.t) == len(rp.qpos) == len(rp.speed)
    # the hand speed is the profile times one constant k = path length / profile distance
    assert rp.target_speed.max() == pytest.approx(rp.k * profile.max(), rel=0.02)
    assert np.trapezoid(rp.speed, rp.t) == pytest.approx(s["path_length_m"], rel=0.03)
    # a wrong place is named
    with pytest.raises(KinegenError, match="robot.replay.goal.*unknown place 'kitchen'"):
        replay(scene, cfg, profile, FS, start, "kitchen")


def test_timing_follows_the_profile_and_rejects_bad_ones():
    profile = min_jerk_profile()
    timing = time_profile(profile, FS, length=0.3, rate=100.0)
    assert timing.s[0] == 0 and timing.s[-1] == pytest.approx(0.3)
    assert np.all(np.diff(timing.s) >= 0)
    assert np.gradient(timing.s, timing.t).max() == pytest.approx(timing.speed.max(), rel=0.02)
    for bad in (np.array([0.1, np.nan, 0.2]), np.array([0.1, -0.2, 0.1]), np.zeros(5)):
        with pytest.raises(KinegenError):
            time_profile(bad, FS, 0.3, 100.0)


def test_the_robot_motion_measured_back_is_the_profile(scene, cfg):
    profile = min_jerk_profile(2.5)
    rp = replay(scene, cfg, profile, FS, "B-lower-left", "scale")
    seen = observed_profile(rp, float(cfg.control_rate), Preprocessing())
    assert abs(len(seen) - len(profile)) <= 2
    n = min(len(seen), len(profile))
    assert relative_rmse(seen[:n], profile[:n]) < 0.1
    # the no-robot baseline through the same chain sees nearly what the robot's motion gives
    base = chain_only_profile(profile, FS, float(cfg.control_rate), Preprocessing())
    m = min(len(base), len(seen))
    assert abs(len(base) - len(seen)) <= 1 and relative_rmse(seen[:m], base[:m]) < 0.05


def test_legibility_summary_counts_weight_and_carefulness():
    true = np.array([0, 1, 2, 3, 3])
    pred = np.array([0, 0, 2, 2, 3])  # W2-NC read as W1-NC (weight wrong), one W2-C as W1-C (weight wrong)
    s = legibility_summary(true, pred, STUDY)
    assert s["accuracy_classes"] == pytest.approx(60.0)
    assert s["accuracy_careful"] == pytest.approx(100.0)
    assert s["accuracy_weight"] == pytest.approx(60.0)
    assert s["confusion"][3] == [0.0, 0.0, 50.0, 50.0]


def test_csv_export_round_trips_and_npz_holds_names(tmp_path, scene, cfg):
    rp = replay(scene, cfg, min_jerk_profile(1.5), FS, "scale", "A-upper-right")
    write_csv(tmp_path / "traj.csv", rp.t, rp.joints, rp.positions)
    t, joints, q = read_csv(tmp_path / "traj.csv")
    assert joints == rp.joints and np.allclose(t, rp.t) and np.allclose(q, rp.positions, atol=1e-8)
    write_npz(tmp_path / "traj.npz", rp.t, rp.joints, rp.positions)
    z = np.load(tmp_path / "traj.npz")
    assert list(z["joint_names"]) == rp.joints and z["positions"].shape == (len(rp.t), len(rp.joints))
    (tmp_path / "bad.csv").write_text("t,a\n0,1\n")
    with pytest.raises(KinegenError, match="bad.csv:1: not a joint trajectory"):
        read_csv(tmp_path / "bad.csv")


def test_rerun_recording_is_valid_and_holds_the_entities(tmp_path, scene, cfg):
    from kinegen.robot import recording

    rp = replay(scene, cfg, min_jerk_profile(1.0), FS, "A-lower-right", "scale")
    rec = recording.open_recording(tmp_path / "r.rrd")
    recording.log_replay(rec, scene, rp, "synthetic", np.zeros(3), "synthetic", every=10)
    recording.log_replay(rec, scene, rp, "real", np.array([0, 0.9, 0]), "real", every=10)
    rec.flush()
    rec.disconnect()
    rerun = Path(sys.executable).parent / "rerun"
    ok = subprocess.run([str(rerun), "rrd", "verify", str(tmp_path / "r.rrd")], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    printed = subprocess.run([str(rerun), "rrd", "print", "-v", str(tmp_path / "r.rrd")], capture_output=True,
                             text=True).stdout
    for entity in ("/synthetic/robot/", "/real/robot/", "/synthetic/glass", "/synthetic/path/target",
                   "/plots/speed/synthetic/achieved", "/real/setup/"):
        assert entity in printed, entity


def test_one_headless_frame_is_not_empty(scene, cfg):
    from kinegen.robot import render

    small = OmegaConf.merge(cfg.render, {"width": 160, "height": 120, "fps": 1, "control_rate": 1})
    (frame,) = render.frames(scene, scene.home[None], small)
    assert frame.shape == (120, 160, 3)
    assert frame.std() > 10 and len(np.unique(frame.reshape(-1, 3), axis=0)) > 50


def test_replay_stage_says_what_to_train_first(tmp_path, stage_error):
    from tests.conftest import write_manifest_dataset

    manifest = write_manifest_dataset(tmp_path / "rec", per_class=3)
    line = stage_error("stage=replay", "class=W1-C", "profile=smoke", "data=manifest", f"data.manifest={manifest}",
                       "data.min_trials=2", "logger=none")
    assert "no synthetic set for class W1-C" in line and "python run.py class=W1-C" in line
    assert not (tmp_path / "outputs" / "replay").exists()


def test_the_observer_is_the_same_for_the_same_seed():
    from kinegen.robot.legibility import classify, train_observer

    rng = np.random.default_rng(0)
    real = {n: [min_jerk_profile(d) * (1 + 0.1 * rng.standard_normal()) for _ in range(6)]
            for n, d in (("W1-NC", 1.4), ("W2-NC", 1.6), ("W1-C", 2.6), ("W2-C", 3.0))}
    small = OmegaConf.create({"units": 8, "fc_units": 8, "lr": 1e-2, "impl": "stock", "batch_size": 8, "epochs": 3})
    probe = [min_jerk_profile(1.5), min_jerk_profile(2.8)]
    a = train_observer(real, small, seed=3, progress=False)
    b = train_observer(real, small, seed=3, progress=False)
    assert all(torch.equal(p, q) for p, q in zip(a.parameters(), b.parameters()))
    assert (classify(a, probe) == classify(b, probe)).all()
