"""MuJoCo's offscreen renderer for an env, or one line on which OpenGL backend to set."""

from __future__ import annotations

import os

import mujoco

from gaitlab.errors import GaitlabError, first_line

FRAME_HEIGHT, FRAME_WIDTH = 480, 640  # px; MuJoCo's default offscreen buffer


def open_renderer(model: mujoco.MjModel) -> mujoco.Renderer:
    """MuJoCo's offscreen renderer, or one line saying which OpenGL backend to set.

    MuJoCo picks its backend (MUJOCO_GL) when it is first imported, so a library user on a machine
    without a display has to set it before importing anything that imports MuJoCo.
    """
    try:
        return mujoco.Renderer(model, height=FRAME_HEIGHT, width=FRAME_WIDTH)
    except Exception as error:  # the GL backends raise a variety of errors
        backend = os.environ.get("MUJOCO_GL", "(unset: glfw)")
        raise GaitlabError(f"MuJoCo could not open an OpenGL context (MUJOCO_GL={backend}: "
                           f"{first_line(error)}); without a "
                           "display, install OSMesa (libosmesa6) and set MUJOCO_GL=osmesa (or egl) before Python "
                           "imports mujoco") from None
