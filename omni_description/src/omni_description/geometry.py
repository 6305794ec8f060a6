"""The one geometry of omni_car, read from ``config/geometry.yaml``.

Shared by the URDF (xacro reads the same YAML), the simulator's wheel contact model and the
kinematics. Lengths in metres, angles in radians unless a name says ``_deg``. No rospy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

DEFAULT_PATH = Path(__file__).resolve().parents[2] / 'config' / 'geometry.yaml'


@dataclass(frozen=True)
class WheelSpec:
    name: str           # URDF prefix, e.g. 'front_left' (joint '<name>_rim_joint')
    angle_deg: float    # position angle gamma of the wheel about the centre [deg], CCW from x_b


@dataclass(frozen=True)
class RobotGeometry:
    wheel_radius: float         # r [m], outer (roller envelope) radius
    wheel_width: float          # [m]
    wheel_joint_x: float        # |x| of the rim joint origins in base_link [m]
    wheel_joint_y: float        # |y| of the rim joint origins in base_link [m]
    wheel_joint_z: float        # z of the rim joint origins in base_link [m]
    wheel_inset: float          # mid-plane offset from the joint origin along the axle [m]
    base_link_height: float     # base_footprint -> base_link z [m]
    body_half_size: float       # half the side of the square body [m]
    wheels: tuple[WheelSpec, ...]
    footprint: tuple[tuple[float, float], ...]  # the costmaps' polygon [m], base_footprint

    @property
    def contact_radius(self) -> float:
        """R [m]: distance from the robot centre to where each wheel touches the ground."""
        return math.hypot(self.wheel_joint_x, self.wheel_joint_y) - self.wheel_inset

    @property
    def wheel_names(self) -> list[str]:
        """Wheel names in kinematic order (i = 1..n of the report)."""
        return [w.name for w in self.wheels]

    @property
    def wheel_angles(self) -> list[float]:
        """Wheel position angles gamma_i [rad] in kinematic order."""
        return [math.radians(w.angle_deg) for w in self.wheels]

    @property
    def rim_joint_names(self) -> list[str]:
        return [f'{n}_rim_joint' for n in self.wheel_names]

    def outline(self, step: float = 0.02) -> np.ndarray:
        """Points (N, 2) [m] on the robot's real outline in base_footprint, every ``step``: the
        edges of the body and, for each wheel, its extent along the diagonal (the wheel's width
        around the contact radius R) times its diameter across it."""
        h = self.body_half_size
        s = np.arange(-h, h + 1e-9, step)
        one = np.full_like(s, h)
        pts = [np.stack([a, b], axis=1) for a, b in ((s, one), (s, -one), (one, s), (-one, s))]
        r = self.contact_radius
        radial = np.linspace(r - self.wheel_width / 2, r + self.wheel_width / 2, 4)
        across = np.linspace(-self.wheel_radius, self.wheel_radius, 7)
        for g in self.wheel_angles:
            u, t = np.array([np.cos(g), np.sin(g)]), np.array([-np.sin(g), np.cos(g)])
            pts += [(a * u + k * t)[None] for a in radial for k in across]
        return np.concatenate(pts)

    def joint_origin(self, name: str) -> tuple[float, float, float]:
        """xyz [m] of ``<name>_rim_joint`` in base_link (signs from the wheel's angle)."""
        g = math.radians(self._spec(name).angle_deg)
        return (math.copysign(self.wheel_joint_x, math.cos(g)),
                math.copysign(self.wheel_joint_y, math.sin(g)), self.wheel_joint_z)

    def joint_yaw(self, name: str) -> float:
        """Yaw [rad] of the rim joint (rpy = (pi/2, 0, yaw)): its z axis points to the centre."""
        return math.radians(self._spec(name).angle_deg) - math.pi / 2.0

    def _spec(self, name: str) -> WheelSpec:
        for w in self.wheels:
            if w.name == name:
                return w
        raise KeyError(f'no wheel named {name!r} (have {self.wheel_names})')


def load_geometry(path: str | Path | None = None) -> RobotGeometry:
    """Read the geometry YAML (default: the package's ``config/geometry.yaml``)."""
    p = Path(path) if path is not None else DEFAULT_PATH
    with open(p) as f:
        d = yaml.safe_load(f)
    wheels = tuple(WheelSpec(str(w['name']), float(w['angle_deg'])) for w in d['wheels'])
    return RobotGeometry(
        wheel_radius=float(d['wheel_radius']), wheel_width=float(d['wheel_width']),
        wheel_joint_x=float(d['wheel_joint_x']), wheel_joint_y=float(d['wheel_joint_y']),
        wheel_joint_z=float(d['wheel_joint_z']), wheel_inset=float(d['wheel_inset']),
        base_link_height=float(d['base_link_height']),
        body_half_size=float(d['body_half_size']), wheels=wheels,
        footprint=tuple((float(x), float(y)) for x, y in d['footprint']))
