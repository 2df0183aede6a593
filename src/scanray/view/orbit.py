"""Camera moves of the viewer: orbit about the look-at point, pan, dolly.

Orbit turns the eye about the look-at point on a sphere: ``yaw`` about the camera's up
axis, ``pitch`` about its right axis, the pitch kept short of the poles (the up vector
must not become parallel to the view). Pan moves eye and look-at together in the image
plane, scaled by the distance so a drag moves the scene about as far as the pointer.
Dolly scales the distance to the look-at point. Cameras are ``[camera]`` dicts.
"""

from __future__ import annotations

import math

import numpy as np

#: closest the view direction comes to the up axis (radians): keeps camera.up valid
POLE_MARGIN = math.radians(2.0)
#: smallest and largest eye distance a dolly reaches, relative to the starting one
DOLLY_MIN, DOLLY_MAX = 1e-3, 1e3


def _frame(cam: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    eye = np.asarray(cam["position"], dtype=float)
    at = np.asarray(cam["look_at"], dtype=float)
    up = np.asarray(cam["up"], dtype=float)
    up = up / np.linalg.norm(up)
    off = eye - at
    return eye, at, up, off, float(np.linalg.norm(off))


def orbit(cam: dict, yaw: float, pitch: float) -> dict:
    """``cam`` turned by ``yaw`` (radians, about up) and ``pitch`` (about right)."""
    eye, at, up, off, r = _frame(cam)
    # angle of the offset from the up axis, kept inside (margin, pi - margin)
    theta = math.acos(max(-1.0, min(1.0, float(off @ up) / r)))
    pitch = max(POLE_MARGIN - theta, min(math.pi - POLE_MARGIN - theta, pitch))
    off = _rotate(off, up, yaw)
    right = np.cross(up, off)
    if np.linalg.norm(right) > 0:
        off = _rotate(off, right / np.linalg.norm(right), pitch)
    return {**cam, "position": (at + off).tolist()}


def pan(cam: dict, dx: float, dy: float) -> dict:
    """Move eye and look-at by (dx, dy) image heights (x right, y down on screen)."""
    eye, at, up, off, r = _frame(cam)
    f = -off / r
    right = np.cross(f, up)
    right /= np.linalg.norm(right)
    u = np.cross(right, f)
    h = 2.0 * r * math.tan(math.radians(float(cam.get("fov", 45.0))) / 2)
    move = h * (-dx * right + dy * u)
    return {**cam, "position": (eye + move).tolist(), "look_at": (at + move).tolist()}


def dolly(cam: dict, factor: float, start_distance: float | None = None) -> dict:
    """Scale the eye's distance to the look-at point by ``factor`` (> 0), kept within
    DOLLY_MIN..DOLLY_MAX of ``start_distance``."""
    eye, at, up, off, r = _frame(cam)
    r0 = start_distance or r
    r1 = max(DOLLY_MIN * r0, min(DOLLY_MAX * r0, r * factor))
    return {**cam, "position": (at + off * (r1 / r)).tolist()}


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation of v about the unit axis."""
    c, s = math.cos(angle), math.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * float(axis @ v) * (1 - c)


def camera_toml(cam: dict) -> str:
    """The camera as a ``[camera]`` block to paste into a scene file."""
    def vec(v):
        return "[" + ", ".join(f"{float(x):.6g}" for x in v) + "]"

    lines = ["[camera]", f"position = {vec(cam['position'])}", f"look_at = {vec(cam['look_at'])}",
             f"up = {vec(cam['up'])}", f"fov = {float(cam['fov']):.6g}",
             f"width = {int(cam['width'])}", f"height = {int(cam['height'])}"]
    return "\n".join(lines) + "\n"
