"""`gaitlab render`: a video and snapshots through MuJoCo's offscreen renderer, headless with OSMesa."""

import ctypes.util
import os

import imageio.v3 as iio
import numpy as np
import pytest
from typer.testing import CliRunner

from gaitlab import render
from gaitlab.cli import app

needs_gl = pytest.mark.skipif(
    ctypes.util.find_library("OSMesa") is None and not os.environ.get("MUJOCO_GL") and not os.environ.get("DISPLAY"),
    reason="no OpenGL for MuJoCo: OSMesa (libosmesa6) is not installed, and neither MUJOCO_GL nor DISPLAY is set",
)


@needs_gl
def test_render_writes_a_video_of_the_episode_and_snapshots(tiny_run):
    from gaitlab.envs import renderer  # after render() has settled MUJOCO_GL

    # This process has imported MuJoCo (the fixtures trained), so render runs in a child process.
    files = render.render(tiny_run, overrides=["task.episode_steps=6"])
    video, *snapshots, strip_png, strip_pdf = files
    assert strip_png.name == "snapshots_strip.png" and strip_pdf.name == "snapshots_strip.pdf"
    assert video == tiny_run / "render" / "episode.mp4" and video.stat().st_size > 0
    frames = iio.imread(video)
    assert frames.shape == (6, renderer.FRAME_HEIGHT, renderer.FRAME_WIDTH, 3) and frames.std() > 0
    assert 1 <= len(snapshots) <= render.MAX_SNAPSHOTS
    for snapshot in snapshots:
        assert snapshot.name.startswith("left_foot_peak_t") and snapshot.parent == video.parent
        assert iio.imread(snapshot).shape == (renderer.FRAME_HEIGHT, renderer.FRAME_WIDTH, 3)


@needs_gl
def test_a_scheduled_render_has_one_snapshot_per_part_and_a_titled_strip_of_them(tiny_run, capfd):
    files = render.render(tiny_run, overrides=["task.episode_steps=6"],
                          schedule=[(0.09, ["style.clearance=0.2", "style.period=0.72"])])
    # the fixed-style policy is asked for a style it never trained at: said, as gaitlab eval says it
    assert "--at 0.09:style.clearance=0.2,style.period=0.72: style.clearance=0.2: the policy trained at 0.12 only" \
        in capfd.readouterr().err
    video, *snapshots, strip_png, strip_pdf = files
    assert len(snapshots) == 2 and all(s.name.startswith("left_foot_peak_t") for s in snapshots)
    first, second = (float(s.name.removeprefix("left_foot_peak_t").removesuffix("s.png")) for s in snapshots)
    # One snapshot before the switch, one after: the switch applies from the step that ends at 0.12 s.
    assert first <= 0.09 < second
    assert strip_png.name == "snapshots_strip.png" and strip_pdf.name == "snapshots_strip.pdf"
    height, width, _ = iio.imread(strip_png).shape
    assert width > 1.5 * height  # two panels side by side


def test_cli_render_of_a_missing_run_is_one_line_with_exit_code_2():
    result = CliRunner().invoke(app, ["render", "runs/nowhere"])
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and "runs/nowhere: no such run folder" in result.stderr


def test_snapshots_are_the_peaks_of_the_highest_complete_swings():
    #                     0    1    2    3    4    5    6    7    8    9   10   11
    height = np.array([0.0, 0.1, 0.3, 0.2, 0.0, 0.1, 0.2, 0.0, 0.4, 0.5, 0.0, 0.9])
    contact = np.array([1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0], dtype=bool)  # step 11: a swing cut by the end
    assert render.snapshot_steps(height, contact, limit=2) == [2, 9]
    assert render.snapshot_steps(height, contact, limit=5) == [2, 6, 9]
    # Without a complete swing: the highest moment of all.
    assert render.snapshot_steps(height[:2], contact[:2]) == [1]


def test_a_scheduled_episode_has_one_snapshot_per_part():
    #                     0    1    2    3    4    5    6    7    8    9   10   11
    height = np.array([0.0, 0.1, 0.3, 0.2, 0.0, 0.1, 0.2, 0.0, 0.4, 0.5, 0.0, 0.9])
    contact = np.array([1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0], dtype=bool)
    # Parts [0, 5), [5, 8), [8, 12): the peak of each part's highest complete swing; the last part has
    # none (8-9 is cut by the part's start, 11 by the episode's end), so its highest step.
    assert render.scheduled_snapshot_steps(height, contact, [0, 5, 8]) == [2, 6, 11]
    assert render.scheduled_snapshot_steps(height, contact, [0]) == [9]


def test_a_strip_panel_is_titled_with_the_time_style_and_command_of_its_step():
    row = {"t": 6.09, "style_clearance": 0.2, "style_double_support_ratio": 0.25, "style_period": 0.72,
           "command_vx": 0.45, "command_vy": -0.1}
    assert render.snapshot_title(row) == "t = 6.09 s: clearance 0.2 m\nΔh/h 0.25, T 0.72 s, v (0.45, -0.1) m/s"
    small = {**row, "style_clearance": 0.0537, "style_period": 0.562, "command_vx": 0.4015, "command_vy": 0.0}
    assert render.snapshot_title(small) == "t = 6.09 s: clearance 0.0537 m\nΔh/h 0.25, T 0.562 s, v (0.402, 0) m/s"


def test_osmesa_is_chosen_only_without_a_display_or_a_choice(monkeypatch):
    monkeypatch.setattr(render.sys, "platform", "linux")
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.delenv("DISPLAY", raising=False)
    assert render.gl_environment() == {"MUJOCO_GL": "osmesa"}
    monkeypatch.setenv("DISPLAY", ":0")
    assert render.gl_environment() == {}
    monkeypatch.delenv("DISPLAY")
    monkeypatch.setenv("MUJOCO_GL", "egl")
    assert render.gl_environment() == {}


def test_rendering_from_the_library_without_any_opengl_says_what_to_set_in_one_line(tmp_path):
    import subprocess
    import sys

    code = ("import gymnasium, gaitlab\n"
            "env = gymnasium.make('gaitlab/SineGait-v0', render_mode='rgb_array')\n"
            "env.reset(seed=0)\n"
            "try:\n    env.render()\nexcept gaitlab.errors.GaitlabError as error:\n    print(error)\n")
    environment = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "PYOPENGL_PLATFORM")}
    environment["MUJOCO_GL"] = "glfw"  # a backend that needs a display, which there is not
    result = subprocess.run([sys.executable, "-c", code], env=environment, capture_output=True, text=True,
                            timeout=120, cwd=tmp_path)
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1 and "set MUJOCO_GL=osmesa" in lines[0], (result.stdout, result.stderr)

