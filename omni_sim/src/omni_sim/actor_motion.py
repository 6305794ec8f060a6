"""Where an SDF actor is at a sim time, as Gazebo classic plays its script (no pybullet).

:class:`ActorMotion` turns an :class:`omni_sim.actors.Actor` into poses (position [m],
quaternion (x, y, z, w)) in the world at sim times [s], vectorised over the times. The rules,
read from Gazebo classic 9-11 (``Actor::LoadScript`` and ``Actor::Update`` in
gazebo/physics/Actor.cc, ``PoseAnimation`` in gazebo/common/Animation.cc) and gz-math
(``Spline``, ``RotationSpline``), are in :mod:`omni_sim.actors`' docstring and
``docs/simulation.md``.
"""
from __future__ import annotations

import bisect
import math

import numpy as np

from omni_sim.actors import SLERP_EULER_LIMIT, Actor


def quaternion_from_rpy(rpy) -> np.ndarray:
    """(N, 4) quaternions (x, y, z, w) of SDF fixed-axis roll, pitch, yaw (N, 3) [rad]."""
    r, p, y = (np.asarray(rpy, dtype=float).reshape(-1, 3) / 2.0).T
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.stack([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy], axis=1)


def euler_from_quaternion(q) -> np.ndarray:
    """(N, 3) roll, pitch, yaw [rad] of (N, 4) quaternions (x, y, z, w)."""
    x, y, z, w = np.asarray(q, dtype=float).reshape(-1, 4).T
    return np.stack([np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                     np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0)),
                     np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))], axis=1)


def _qmul(a, b) -> np.ndarray:
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz],
                    axis=-1)


def _qlog(q) -> np.ndarray:
    """Rotation vector / 2 of unit quaternions (..., 4), as a pure quaternion's (x, y, z)."""
    v, w = q[..., :3], np.clip(q[..., 3], -1.0, 1.0)
    angle = np.arccos(w)
    s = np.sin(angle)
    coeff = np.where(np.abs(s) >= 1e-3, angle / np.where(s == 0, 1.0, s), 1.0)
    return v * coeff[..., None]


def _qexp(v) -> np.ndarray:
    angle = np.linalg.norm(v, axis=-1)
    s = np.sin(angle)
    coeff = np.where(np.abs(s) >= 1e-3, s / np.where(angle == 0, 1.0, angle), 1.0)
    return np.concatenate([v * coeff[..., None], np.cos(angle)[..., None]], axis=-1)


def slerp(u, p, q, shortest: bool = True) -> np.ndarray:
    """Spherical interpolation (N, 4) at fractions ``u`` (N,) from ``p`` to ``q`` (N, 4);
    ``shortest`` flips ``q`` to the near hemisphere; nearly equal ends fall back to a lerp."""
    u = np.asarray(u, dtype=float)[:, None]
    cos = np.sum(p * q, axis=1)
    flip = (cos < 0.0) & shortest
    q = np.where(flip[:, None], -q, q)
    cos = np.where(flip, -cos, cos)[:, None]
    near = np.abs(cos) >= 1.0 - 1e-3
    angle = np.arctan2(np.sqrt(np.maximum(1.0 - cos * cos, 0.0)), cos)
    sin = np.where(near, 1.0, np.sin(angle))
    arc = (np.sin((1.0 - u) * angle) * p + np.sin(u * angle) * q) / sin
    lerp = (1.0 - u) * p + u * q
    out = np.where(near, lerp / np.linalg.norm(lerp, axis=1, keepdims=True), arc)
    return out


def _squad_tangents(quats: np.ndarray) -> np.ndarray:
    """Shoemake's intermediate quaternions of one trajectory's keyframes (K, 4)."""
    k = len(quats)
    if k < 2:
        return quats.copy()
    closed = np.allclose(quats[0], quats[-1])
    nxt = np.r_[np.arange(1, k), 1 if closed else k - 1]
    prv = np.r_[k - 2 if closed else 0, np.arange(0, k - 1)]
    inv = quats * np.array([-1.0, -1.0, -1.0, 1.0])
    pre = -0.25 * (_qlog(_qmul(inv, quats[nxt])) + _qlog(_qmul(inv, quats[prv])))
    return _qmul(quats, _qexp(pre))


def _hermite_tangents(pos: np.ndarray, tension: float) -> np.ndarray:
    """gz-math Spline tangents of one trajectory's keyframe positions (K, 3)."""
    k = len(pos)
    if k < 2:
        return np.zeros_like(pos)
    f = 0.5 * (1.0 - tension)
    closed = np.allclose(pos[0], pos[-1], rtol=0.0, atol=1e-6)
    out = np.empty_like(pos)
    out[1:-1] = f * (pos[2:] - pos[:-2])
    out[0] = f * (pos[1] - (pos[-2] if closed else pos[0]))
    out[-1] = out[0] if closed else f * (pos[-1] - pos[-2])
    return out


class ActorMotion:
    """An actor's script compiled into per-segment polynomials: the pose at any sim time.

    One evaluation is plain float arithmetic on precomputed coefficients (a few microseconds:
    it runs once per physics step per actor); :meth:`poses_at` loops over many times."""

    def __init__(self, actor: Actor):
        self.actor = actor
        sc = actor.script
        self.loop, self.delay, self.length = sc.loop, sc.delay_start, sc.length
        self.rest = (tuple(float(v) for v in actor.pose[:3]),
                     tuple(quaternion_from_rpy(actor.pose[3:])[0].tolist()))
        durations = [tr.duration for tr in sc.trajectories]
        self.ends = np.cumsum(durations).tolist()
        self.key_time, self.bounds, self.segments = [], [], []
        for start, tr in zip(np.subtract(self.ends, durations), sc.trajectories, strict=True):
            times = np.array([0.0] + [w.time for w in tr.waypoints[1:]]) + start
            poses = np.array([w.pose for w in tr.waypoints], dtype=float)
            first = len(self.key_time)
            self.bounds.append((first, first + len(times) - 1, len(self.segments)))
            self.key_time.extend(times.tolist())
            self.segments.extend(_segments(times, poses, tr.tension))

    def script_time(self, t: float, play_start: float | None = 0.0) -> float | None:
        """Script time [s] at sim time ``t`` [s]; None where the actor stands at its
        ``<pose>`` (not played, no trajectory, or waiting for its first ``delay_start``)."""
        if play_start is None or not self.segments:
            return None
        c = t - play_start - self.delay
        if c < 0.0:
            return None
        if not self.loop:
            return min(c, self.length)
        period = self.length + self.delay
        r = c % period if period > 0.0 else 0.0
        return r if r < self.length else 0.0

    def pose_at(self, t: float, play_start: float | None = 0.0) -> tuple[tuple, tuple]:
        """Position (x, y, z) [m] and quaternion (x, y, z, w) at sim time ``t`` [s]."""
        s = self.script_time(t, play_start)
        if s is None:
            return self.rest
        traj = min(bisect.bisect_left(self.ends, s), len(self.ends) - 1)
        lo, hi, seg = self.bounds[traj]
        k = min(max(bisect.bisect_right(self.key_time, s) - 1, lo), max(hi - 1, lo))
        return self.segments[seg + k - lo].at(s)

    def poses_at(self, times, play_start: float | None = 0.0):
        """Positions (N, 3) [m] and quaternions (N, 4) at sim times ``times`` (N,) [s]."""
        out = [self.pose_at(float(t), play_start) for t in np.atleast_1d(times)]
        return (np.array([p for p, _ in out]).reshape(-1, 3),
                np.array([q for _, q in out]).reshape(-1, 4))


class _Segment:
    """From one keyframe to the next: the Hermite cubic's coefficients and the rotation."""

    __slots__ = ('t0', 'span', 'coeffs', 'p', 'q', 'angle', 'squad')

    def __init__(self, t0, span, coeffs, p, q, squad):
        self.t0, self.span, self.coeffs, self.squad = t0, span, coeffs, squad
        cos = float(np.dot(p, q))
        if cos < 0.0:                     # shortest path
            q, cos = -q, -cos
        self.p, self.q = tuple(p.tolist()), tuple(q.tolist())
        self.angle = math.acos(min(cos, 1.0)) if cos < 1.0 - 1e-3 else None   # None: lerp

    def at(self, s: float) -> tuple[tuple, tuple]:
        u = min(max((s - self.t0) / self.span, 0.0), 1.0) if self.span > 0.0 else 0.0
        c3, c2, c1, c0 = self.coeffs
        pos = tuple(((c3[i] * u + c2[i]) * u + c1[i]) * u + c0[i] for i in range(3))
        if self.angle is None:
            quat = tuple((1.0 - u) * a + u * b for a, b in zip(self.p, self.q, strict=True))
            n = math.sqrt(sum(v * v for v in quat))
            quat = tuple(v / n for v in quat)
        else:
            sin = math.sin(self.angle)
            wa, wb = math.sin((1.0 - u) * self.angle) / sin, math.sin(u * self.angle) / sin
            quat = tuple(wa * a + wb * b for a, b in zip(self.p, self.q, strict=True))
        if self.squad is not None:
            a, b = self.squad
            inner = slerp([u], a[None], b[None], shortest=False)
            quat = tuple(slerp([2 * u * (1 - u)], np.array([quat]), inner, False)[0].tolist())
        return pos, quat


def _segments(times: np.ndarray, poses: np.ndarray, tension: float) -> list[_Segment]:
    """The segments of one trajectory (a single keyframe: one segment that stands still)."""
    pos, quat = poses[:, :3], quaternion_from_rpy(poses[:, 3:])
    tan, qtan = _hermite_tangents(pos, tension), _squad_tangents(quat)
    euler = euler_from_quaternion(quat)
    hermite = np.array([[2.0, -2.0, 1.0, 1.0], [-3.0, 3.0, -2.0, -1.0], [0.0, 0.0, 1.0, 0.0],
                        [1.0, 0.0, 0.0, 0.0]])
    out = []
    for k in range(max(len(times) - 1, 1)):
        n = min(k + 1, len(times) - 1)
        coeffs = hermite @ np.stack([pos[k], pos[n], tan[k], tan[n]])     # rows t^3 .. 1
        squad = (qtan[k], qtan[n]) if np.all(np.abs(euler[n] - euler[k])
                                             >= SLERP_EULER_LIMIT) else None
        out.append(_Segment(float(times[k]), float(times[n] - times[k]),
                            tuple(tuple(r) for r in coeffs.tolist()), quat[k], quat[n], squad))
    return out
