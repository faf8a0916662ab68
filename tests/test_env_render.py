"""LipmPush-v0's rendering: rgb and depth frames headless, the camera that follows the robot, the
floor that shows it walking, a window that exits cleanly, and Python errors (never a C abort)
where there is no display or no OpenGL; the ``*_list`` modes, a frame per control period and its
video, and the cameras of Gymnasium's MuJoCo arguments."""

from __future__ import annotations

import itertools
import os
import shutil
import signal
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.passive_env_checker import env_render_passive_checker

from lipm_push_env.envs.env import CAMERA, ENV_ID
from lipm_push_env.envs.registration import ENV_ID_V2, ENV_ID_V3, make
from lipm_push_env.envs.scenarios import OBSTACLE_KINDS, V2_KINDS
from lipm_push_env.envs.video import RecordVideo
from lipm_push_env.sim.rendering import has_display
from lipm_push_env.experiments.walking import simulate_walk

ZERO = np.zeros(2, dtype=np.float32)


def rendering_env(mode: str, env_id: str = ENV_ID, **kwargs) -> gym.Env:
    """An env in ``mode`` with its first frame rendered; skipped, with the reason, where no GL works."""
    env = gym.make(env_id, render_mode=mode, width=160, height=120, **kwargs)
    env.reset(seed=0)
    try:
        env.render()
    except RuntimeError as error:
        env.close()
        pytest.skip(f"no offscreen OpenGL on this machine: {error}")
    return env


def test_rgb_array_frame_shows_the_scene():
    env = rendering_env("rgb_array")
    try:
        env.step(ZERO)
        frame = env.render()
        assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
        assert frame.std() > 5  # not a blank image
        env_render_passive_checker(env)
    finally:
        env.close()


def test_depth_array_frame_is_a_finite_float_image():
    env = rendering_env("depth_array")
    try:
        depth = env.render()
        assert depth.shape == (120, 160) and depth.dtype == np.float32
        assert np.all(np.isfinite(depth)) and depth.min() > 0 and depth.max() > depth.min()
    finally:
        env.close()


@pytest.mark.parametrize(("env_id", "kinds"), [(ENV_ID, V2_KINDS), (ENV_ID_V3, OBSTACLE_KINDS)])
def test_each_obstacle_kind_looks_different_at_640x480(env_id, kinds):
    """The same reset (seed, contact phase) with each obstacle kind: only the obstacle differs, and it
    differs between every two kinds over a visible part of the frame (v3's eight too)."""
    env = make(env_id, render_mode="rgb_array", width=640, height=480)
    frames = {}
    try:
        for kind in kinds:
            env.reset(seed=0, options={"obstacle_kind": kind, "contact_phase": 0.5, "stride_m": 0.1, "step_period_s": 1.0})
            frames[kind] = env.render().astype(int)
    except RuntimeError as error:
        pytest.skip(f"no offscreen OpenGL on this machine: {error}")
    finally:
        env.close()
    for a, b in itertools.combinations(kinds, 2):
        changed = np.abs(frames[a] - frames[b]).max(axis=2) > 40
        assert changed.mean() > 0.01, (a, b, changed.mean())  # over 1% of the frame, ~3000 pixels


def test_the_camera_follows_the_robot():
    """The side camera tracks the robot's centre of mass: their distance stays the same while it walks."""
    env = gym.make(ENV_ID)
    env.reset(seed=0, options={"obstacle_kind": "wall"})
    sim = env.unwrapped.simulation
    camera = sim.model.camera(CAMERA).id

    def offset() -> float:
        return float(sim.data.cam_xpos[camera, 0] - sim.data.subtree_com[sim.biped.root_body, 0])

    start, com_start = offset(), sim.biped.com(sim.data)[0]
    for _ in range(15):
        env.step(ZERO)
    assert sim.biped.com(sim.data)[0] - com_start > 0.05  # it walked
    assert offset() == pytest.approx(start, abs=1e-9)


def test_a_walk_is_seen_moving_over_the_floor():
    """The camera tracks the robot, so only the floor shows that it walks: the floor beside it
    stays as it is while the robot stands and changes under 2 s of walking (a uniform floor would not)."""
    fps = 2.0
    try:
        walk = simulate_walk(4, video_fps=fps, video_size=(160, 120))
    except RuntimeError as error:
        if "OpenGL" not in str(error):
            raise
        pytest.skip(f"no offscreen OpenGL on this machine: {error}")
    frames = np.array(walk.frames, dtype=float)
    frame_com_x = np.interp(np.arange(len(frames)) / fps, walk.log["time_s"], walk.log["com_x_m"])
    set_off = np.flatnonzero(np.abs(frame_com_x - frame_com_x[0]) < 0.005)[-1]  # the last frame before it walks
    walked = set_off + round(2 * fps)
    assert set_off >= fps and frame_com_x[walked] - frame_com_x[set_off] > 0.1

    height, width = frames.shape[1:3]
    floor = np.concatenate([frames[:, 3 * height // 4 :, : width // 3], frames[:, 3 * height // 4 :, 2 * width // 3 :]], axis=2)

    def change(a: int, b: int) -> float:
        """Mean absolute change of the floor beside the robot between two frames [0-255 levels]."""
        return float(np.abs(floor[a] - floor[b]).mean())

    assert change(0, set_off) < 2
    assert change(set_off, walked) > 20


HUMAN_EPISODE = (
    "import gymnasium as gym, numpy as np\n"
    f"env = gym.make('lipm_push_env:{ENV_ID}', render_mode='human')\n"
    "env.reset(seed=0)\n"
    "for _ in range(3):\n"
    "    env.step(np.zeros(2, dtype=np.float32))\n"
    "print('stepped', flush=True)\n"
)


def display_command() -> list[str]:
    """The command prefix that gives a child process a display: xvfb-run where Xvfb is installed
    (no window pops up), else the user's display; skip where neither exists."""
    if shutil.which("xvfb-run") and shutil.which("xauth"):
        return ["xvfb-run", "-a"]
    if has_display():
        return []
    pytest.skip("no display for render_mode='human': xvfb-run (packages xvfb, xauth) is not installed and $DISPLAY is unset")


@pytest.mark.parametrize("closes, runs", [(True, 5), (False, 3)], ids=["env.close()", "no close()"])
def test_human_mode_steps_in_a_window_and_the_process_exits_cleanly(closes, runs):
    """make, reset, three steps, (close,) exit, in fresh processes: exit code 0 every time, where a
    window drawn in a background thread made the exit segfault or hang in most runs."""
    command = [*display_command(), sys.executable, "-c", HUMAN_EPISODE + ("env.close()\n" if closes else "")]
    for run in range(runs):
        child = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            out, err = child.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, signal.SIGKILL)
            child.communicate()
            pytest.fail(f"run {run + 1}/{runs} hung (killed after 60 s)")
        assert child.returncode == 0, f"run {run + 1}/{runs} exited with {child.returncode}: {err}"
        assert out.strip() == "stepped"
        assert "GLFWError" not in err and "Exception ignored" not in err, err


def test_headless_rgb_array_works_without_mujoco_gl_or_fails_with_a_python_error():
    """In a fresh process with no display and MUJOCO_GL unset the env picks egl or osmesa itself."""
    code = (
        "import gymnasium as gym, numpy as np\n"
        f"env = gym.make('lipm_push_env:{ENV_ID}', render_mode='rgb_array', width=64, height=48)\n"
        "env.reset(seed=0)\n"
        "try:\n"
        "    frame = env.render()\n"
        "except RuntimeError as error:\n"
        "    print('RuntimeError', error)\n"
        "else:\n"
        "    import os; print('frame', frame.shape, os.environ['MUJOCO_GL'])\n"
    )
    environ = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL")}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=environ)
    assert done.returncode == 0, done.stderr
    out = done.stdout.strip()
    if out.startswith("RuntimeError"):
        assert "OpenGL" in out
        pytest.skip(f"no offscreen OpenGL here; the env said: {out}")
    assert out in ("frame (48, 64, 3) egl", "frame (48, 64, 3) osmesa")


def test_human_mode_without_a_display_raises_a_python_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    env = gym.make(ENV_ID, render_mode="human")
    with pytest.raises(RuntimeError, match=r"render_mode='human' needs a display"):
        env.reset(seed=0)  # human mode renders every reset and step
    env.close()


def test_render_without_a_mode_warns_and_returns_none():
    env = gym.make(ENV_ID).unwrapped
    env.reset(seed=0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert env.render() is None
    assert any("render_mode" in str(w.message) for w in caught)


@pytest.mark.skipif(not has_display(), reason="no display: 'human' mode cannot open a window (rgb and depth are checked above)")
def test_gymnasium_render_check_over_every_mode():
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make(ENV_ID).unwrapped)


def test_offscreen_buffer_grows_for_large_frames():
    env = gym.make(ENV_ID, render_mode="rgb_array", width=800, height=600)
    env.reset(seed=0)
    try:
        frame = env.render()
    except RuntimeError as error:
        pytest.skip(f"no offscreen OpenGL on this machine: {error}")
    finally:
        env.close()
    assert frame.shape == (600, 800, 3)


def stepped_frames(env: gym.Env, steps: int, action) -> list:
    """``render()`` after the reset and after each of ``steps`` steps (the env was just reset with seed 0)."""
    frames = [env.render()]
    for _ in range(steps):
        env.step(action)
        frames.append(env.render())
    return frames


def test_list_modes_return_the_frames_since_the_last_call_one_per_step():
    """rgb_array_list and depth_array_list, natively as RenderCollection made them: the reset's
    frame and one per step, the same as rgb_array's (and depth's) after each, at 1 / dt."""
    for single, listed in (("rgb_array", "rgb_array_list"), ("depth_array", "depth_array_list")):
        one, many = rendering_env(single), rendering_env(listed)
        try:
            assert many.render() == [] and many.metadata["render_fps"] == pytest.approx(10.0)
            many.reset(seed=0)
            expected = stepped_frames(one, 3, ZERO)
            for _ in range(3):
                many.step(ZERO)
            got = many.render()
            assert len(got) == 4 and all(np.array_equal(a, b) for a, b in zip(got, expected)) and many.render() == []
        finally:
            one.close()
            many.close()


def test_a_frame_per_control_period_leaves_the_episode_as_it_is():
    """render_every_control_period: the reset's frame and 5 per step at 50 fps, each step's last the
    step's rgb_array frame, and the same observations as an env that does not render."""
    zero = np.zeros(4, np.float32)
    env, one = rendering_env("rgb_array_list", ENV_ID_V2, render_every_control_period=True), rendering_env("rgb_array", ENV_ID_V2)
    plain = gym.make(ENV_ID_V2)
    try:
        assert env.metadata["render_fps"] == pytest.approx(env.unwrapped.sim_params.control_rate_hz) == 50.0
        first = [env.reset(seed=0)[0], plain.reset(seed=0)[0]]
        assert np.array_equal(*first)
        expected = stepped_frames(one, 3, zero)
        env.render()  # drop the reset's frame: stepped_frames starts from it
        frames = [env.render()]
        for _ in range(3):
            assert np.array_equal(env.step(zero)[0], plain.step(zero)[0])
            frames.append(env.render())
        assert [len(f) for f in frames] == [0, 5, 5, 5]
        assert all(np.array_equal(step[-1], frame) for step, frame in zip(frames[1:], expected[1:]))
        assert not np.array_equal(frames[1][0], frames[1][-1])  # the robot moved within the step
    finally:
        for e in (env, one, plain):
            e.close()


def test_record_video_at_the_control_rate_plays_in_real_time(tmp_path):
    pytest.importorskip("moviepy")
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    env = RecordVideo(
        rendering_env("rgb_array_list", ENV_ID_V2, render_every_control_period=True), str(tmp_path / "videos"),
        episode_trigger=lambda i: True,
    )
    env.reset(seed=0)
    for _ in range(4):
        env.step(np.zeros(4, np.float32))
    env.close()
    reader = imageio_ffmpeg.read_frames(str(tmp_path / "videos" / "rl-video-episode-0.mp4"))
    meta = next(reader)
    assert meta["fps"] == 50.0 and sum(1 for _ in reader) == 1 + 4 * 5  # 0.42 s of simulated time in 0.42 s
    with pytest.raises(ValueError, match="RecordVideo records the frames of a '\\*_list' render mode"):
        RecordVideo(gym.make(ENV_ID, render_mode="rgb_array"), str(tmp_path / "refused"))


def test_camera_id_zero_is_the_side_camera_and_a_camera_config_a_free_view():
    default, by_id = rendering_env("rgb_array"), rendering_env("rgb_array", camera_id=0)
    free = rendering_env("rgb_array", default_camera_config={"distance": 1.5, "azimuth": 45.0, "elevation": -30.0, "lookat": [0.0, 0.0, 0.5]})
    try:
        frames = [env.render() for env in (default, by_id, free)]
        assert np.array_equal(frames[0], frames[1]) and not np.array_equal(frames[0], frames[2])
        assert frames[2].std() > 5
    finally:
        for env in (default, by_id, free):
            env.close()
