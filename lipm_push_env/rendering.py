"""Rendering the biped: offscreen frames that work headless, and a window where there is a display.

MuJoCo's own ``mujoco.Renderer`` fixes its OpenGL backend (``MUJOCO_GL``) when ``mujoco`` is
first imported; :class:`OffscreenRenderer` creates its context itself, after
:func:`choose_gl_backend` has picked egl or osmesa on a machine without a display, so it works
whatever imported ``mujoco`` first. :class:`WindowRenderer` checks for a display before touching
GLFW, which aborts the process in C without one.
"""

from __future__ import annotations

import ctypes.util
import os

import mujoco
import numpy as np


def has_display() -> bool:
    """Whether an X or Wayland display is available to open windows on."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def choose_gl_backend() -> str | None:
    """Make headless offscreen rendering work: with ``MUJOCO_GL`` unset and no display, set it to
    "egl", else "osmesa", whichever library is installed; return the backend (None: the default).

    :class:`OffscreenRenderer` reads ``MUJOCO_GL`` when it creates its OpenGL context (unset, it
    takes GLFW, which needs a display), so this runs just before.
    """
    backend = os.environ.get("MUJOCO_GL")
    if backend or has_display():
        return backend or None
    for name, library in (("egl", "EGL"), ("osmesa", "OSMesa")):
        if ctypes.util.find_library(library):
            os.environ["MUJOCO_GL"] = name
            return name
    raise RuntimeError(
        "offscreen rendering needs an OpenGL platform: there is no display, MUJOCO_GL is unset and neither "
        "libEGL nor libOSMesa is installed (install libegl1 or libosmesa6, or set MUJOCO_GL)"
    )


def _gl_context(backend: str | None, width: int, height: int):
    """An OpenGL context of MuJoCo's binding for ``backend`` ("egl", "osmesa"; else GLFW), made current."""
    try:
        if backend == "egl":
            from mujoco.egl import GLContext
        elif backend == "osmesa":
            from mujoco.osmesa import GLContext
        else:
            from mujoco.glfw import GLContext
        context = GLContext(width, height)
        context.make_current()
    except Exception as error:
        raise RuntimeError(
            f"could not create an offscreen OpenGL context (MUJOCO_GL={backend or 'unset'}): {error}. "
            "Headless machines need MUJOCO_GL=egl (libEGL) or MUJOCO_GL=osmesa (libOSMesa)"
        ) from error
    return context


class OffscreenRenderer:
    """rgb (uint8, H x W x 3) or depth (float32, H x W) frames from one of the model's cameras.

    The depth frame is OpenGL's depth buffer, as Gymnasium's MuJoCo environments return it. The
    OpenGL backend comes from ``MUJOCO_GL``, chosen for a headless machine by
    :func:`choose_gl_backend`. It is read here rather than by ``mujoco.Renderer``, whose backend
    is fixed when ``mujoco`` is first imported, before the environment can choose one.
    """

    def __init__(self, model: mujoco.MjModel, width: int, height: int, camera: str, depth: bool):
        self._context = _gl_context(choose_gl_backend(), width, height)
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self._model = model
        self._depth = depth
        self._scene = mujoco.MjvScene(model, maxgeom=1000)
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = model.camera(camera).id
        self._mjr = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._mjr)
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._frame = np.empty((height, width) if depth else (height, width, 3), np.float32 if depth else np.uint8)

    def render(self, data: mujoco.MjData) -> np.ndarray:
        self._context.make_current()
        mujoco.mjv_updateScene(self._model, data, self._option, None, self._camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._mjr)
        if self._depth:
            mujoco.mjr_readPixels(None, self._frame, self._rect, self._mjr)
        else:
            mujoco.mjr_readPixels(self._frame, None, self._rect, self._mjr)
        return np.flipud(self._frame).copy()  # OpenGL's rows run bottom to top

    def close(self) -> None:
        self._mjr.free()
        self._context.free()


class WindowRenderer:
    """MuJoCo's passive viewer in a window, on one of the model's cameras, showing a copy of the
    simulation's data (a restore replaces the simulation's MjData object).

    Checks for a display before it touches GLFW, which aborts the process in C without one.
    """

    def __init__(self, model: mujoco.MjModel, camera: str):
        if not has_display():
            raise RuntimeError(
                "render_mode='human' needs a display ($DISPLAY or $WAYLAND_DISPLAY is unset); "
                "use render_mode='rgb_array' on a headless machine"
            )
        import mujoco.viewer

        self._model = model
        self._data = mujoco.MjData(model)
        self._viewer = mujoco.viewer.launch_passive(model, self._data, show_left_ui=False, show_right_ui=False)
        self._viewer.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._viewer.cam.fixedcamid = model.camera(camera).id

    def render(self, data: mujoco.MjData) -> None:
        with self._viewer.lock():
            mujoco.mj_copyData(self._data, self._model, data)
        self._viewer.sync()

    def close(self) -> None:
        self._viewer.close()
