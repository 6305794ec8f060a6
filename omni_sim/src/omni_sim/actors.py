"""SDF ``<actor>`` elements: what they say, and where an actor is at a sim time (no pybullet).

:func:`parse_actors` reads every ``<world>/<actor>`` of an SDF text into frozen dataclasses; a
bad element raises :class:`ActorError` naming the file, the line and the element path (the
path as :mod:`omni_sim.sdf_world` writes it). :class:`omni_sim.actor_motion.ActorMotion` gives
an actor's pose at sim time ``t`` [s] in the world frame, as Gazebo classic plays an actor's
script (``Actor::LoadScript`` and ``Actor::Update`` of gazebo/physics/Actor.cc, Gazebo 9-11;
``common::PoseAnimation``; gz-math's ``Spline`` and ``RotationSpline``):

- The script is the trajectories in ``id`` order, played one after another; a trajectory lasts
  as long as its last waypoint's time, and its first waypoint is taken as reached at time 0.
  Between trajectories the pose jumps to the next one's first waypoint (no blending); at a
  shared boundary time the earlier trajectory's last pose is used.
- Position: a cubic Hermite spline through the waypoints, parametrised by the time fraction of
  each segment, tangent ``(1 - tension) / 2 * (p[i+1] - p[i-1])`` (Catmull-Rom at the default
  tension 0; tension 1 stops at every waypoint); at an open end ``(1 - tension) / 2`` times the
  end segment; a closed trajectory (first position == last) wraps its end tangents.
- Orientation: slerp (shortest path) between the waypoints' quaternions when any of the two
  waypoints' Euler angles differs by less than 0.16 rad (a heading-only walker: always), else
  Shoemake's squad with the Catmull-Rom-like intermediate quaternions.
- ``delay_start`` [s] is waited from the start of play (sim time 0 with ``auto_start``); until
  then the actor stands at its own ``<pose>``. With ``loop`` the script repeats and the delay is
  waited again before each cycle, standing at the script's first pose; without it the actor
  stays at the script's last pose. ``auto_start`` false: the actor stands at its ``<pose>``
  until played (``play_start``; Gazebo starts it from a plugin, SDF has no trigger for it).
- Gazebo refreshes an actor at most at 30 Hz of sim time; this module gives the same curve at
  any time asked (the simulator asks at every physics step).

Read and not played: ``<skin>`` (filename, scale) and ``<animation>`` (name, filename, scale,
interpolate_x): the skeleton is never animated; the simulator stands a person-sized cylinder
(scaled by the skin's scale) for it. An actor's ``<link>``s and ``<plugin>``s are ignored.
Units: metres, radians, seconds; quaternions (x, y, z, w).
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
import xml.parsers.expat as expat
from dataclasses import dataclass

SLERP_EULER_LIMIT = 0.16       # [rad] gz-math RotationSpline: below it in any angle, slerp
PERSON_RADIUS = 0.25           # [m] the cylinder that stands for a skin (times its scale)
PERSON_HEIGHT = 1.7            # [m] from the actor's pose upwards (times the skin's scale)
_TRUE, _FALSE = ('true', '1'), ('false', '0')


class ActorError(ValueError):
    """A bad ``<actor>`` element; the message names the file, the line and the element."""


@dataclass(frozen=True)
class Waypoint:
    time: float                    # [s] from the start of its trajectory
    pose: tuple                    # (x, y, z [m], roll, pitch, yaw [rad]) in the world


@dataclass(frozen=True)
class Trajectory:
    id: int
    type: str                      # names the animation played with it (not played here)
    tension: float                 # spline tension (0: Catmull-Rom, 1: stops at waypoints)
    waypoints: tuple[Waypoint, ...]  # sorted by time

    @property
    def duration(self) -> float:
        return self.waypoints[-1].time


@dataclass(frozen=True)
class Script:
    loop: bool = True
    delay_start: float = 0.0       # [s]
    auto_start: bool = True
    trajectories: tuple[Trajectory, ...] = ()   # in id order

    @property
    def length(self) -> float:
        """One cycle's playing time [s] (the delay not counted)."""
        return float(sum(tr.duration for tr in self.trajectories))


@dataclass(frozen=True)
class Skin:
    filename: str
    scale: float = 1.0


@dataclass(frozen=True)
class Animation:
    name: str
    filename: str
    scale: float = 1.0
    interpolate_x: bool = False


@dataclass(frozen=True)
class Actor:
    name: str
    pose: tuple                    # (x, y, z, roll, pitch, yaw) before the script plays
    skin: Skin | None
    animations: tuple[Animation, ...]
    script: Script
    line: int                      # of the <actor> element in its file

    @property
    def body_size(self) -> tuple[float, float]:
        """Radius and height [m] of the cylinder that stands for the actor."""
        scale = self.skin.scale if self.skin else 1.0
        return PERSON_RADIUS * scale, PERSON_HEIGHT * scale


# ----------------------------------------------------------------------------------- parsing

def _parse_with_lines(text: str, path: str):
    """The element tree of ``text`` and each element's line (expat; ElementTree keeps none)."""
    builder, lines = ET.TreeBuilder(), {}
    parser = expat.ParserCreate()
    parser.buffer_text = True

    def start(tag, attrs):
        lines[builder.start(tag, attrs)] = parser.CurrentLineNumber

    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(text, True)
    except expat.ExpatError as e:
        raise ActorError(f'{path}:{e.lineno}: not well-formed XML: {e}') from None
    return builder.close(), lines


class _Reader:
    def __init__(self, path: str, lines: dict):
        self.path, self.lines = path, lines

    def error(self, el, where: str, what: str) -> ActorError:
        return ActorError(f'{self.path}:{self.lines.get(el, 0)}: {where}: {what}')

    def child_text(self, el, tag: str, where: str, required: bool = False):
        c = el.find(tag)
        if c is None:
            if required:
                raise self.error(el, where, f'missing <{tag}>')
            return None, None
        return c, (c.text or '').strip()

    def number(self, el, tag, where, default=None, minimum=None, positive=False):
        c, text = self.child_text(el, tag, where, required=default is None)
        if c is None:
            return default
        try:
            v = float(text)
        except ValueError:
            raise self.error(c, f'{where}/{tag}', f'not a number: {text!r}') from None
        if not math.isfinite(v) or (minimum is not None and v < minimum) or (positive and v <= 0):
            bound = '> 0' if positive else (f'>= {minimum:g}' if minimum is not None else 'finite')
            raise self.error(c, f'{where}/{tag}', f'must be finite and {bound}, got {text!r}')
        return v

    def boolean(self, el, tag, where, default: bool) -> bool:
        c, text = self.child_text(el, tag, where)
        if c is None:
            return default
        if text.lower() not in _TRUE + _FALSE:
            raise self.error(c, f'{where}/{tag}', f'not a bool (true/false/1/0): {text!r}')
        return text.lower() in _TRUE

    def pose(self, el, where: str, required: bool = False) -> tuple:
        c, text = self.child_text(el, 'pose', where, required)
        if c is None:
            return (0.0,) * 6
        if c.get('relative_to') or c.get('frame'):
            raise self.error(c, f'{where}/pose', 'pose relative_to/frame is not supported')
        try:
            vals = tuple(float(v) for v in text.split()) if text else (0.0,) * 6
        except ValueError:
            raise self.error(c, f'{where}/pose', f'not numbers: {text!r}') from None
        if len(vals) != 6 or not all(math.isfinite(v) for v in vals):
            raise self.error(c, f'{where}/pose', f'needs 6 finite numbers, got {text!r}')
        return vals

    def waypoints(self, traj, where: str) -> tuple[Waypoint, ...]:
        out, seen = [], {}
        for k, wp in enumerate(traj.findall('waypoint')):
            w = f'{where}/waypoint[{k}]'
            t = self.number(wp, 'time', w, minimum=0.0)
            if t in seen:
                raise self.error(wp, w, f'a second waypoint at time {t:g} (the first on line '
                                 f'{seen[t]})')
            seen[t] = self.lines.get(wp, 0)
            out.append(Waypoint(t, self.pose(wp, w, required=True)))
        if not out:
            raise self.error(traj, where, 'a trajectory without <waypoint>s (a skeleton '
                             'animation only) cannot be played here')
        return tuple(sorted(out, key=lambda p: p.time))

    def trajectory(self, traj, where: str) -> Trajectory:
        attrs = {}
        for name in ('id', 'type'):
            if traj.get(name) is None:
                raise self.error(traj, where, f'<trajectory> needs the attribute {name}')
        try:
            attrs['id'] = int(traj.get('id'))
            attrs['tension'] = float(traj.get('tension', '0'))
        except ValueError:
            raise self.error(traj, where, f'id must be an integer and tension a number, got '
                             f'id={traj.get("id")!r} tension={traj.get("tension")!r}') from None
        if not math.isfinite(attrs['tension']):
            raise self.error(traj, where, f'tension must be finite, got {attrs["tension"]}')
        w = f'{where}[{attrs["id"]}]'
        return Trajectory(attrs['id'], traj.get('type'), attrs['tension'],
                          self.waypoints(traj, w))

    def script(self, el, where: str) -> Script:
        s = el.find('script')
        if s is None:
            return Script()
        w = f'{where}/script'
        trajs, seen = [], {}
        for traj in s.findall('trajectory'):
            tr = self.trajectory(traj, f'{w}/trajectory')
            if tr.id in seen:
                raise self.error(traj, f'{w}/trajectory[{tr.id}]', f'a second trajectory with '
                                 f'id {tr.id} (the first on line {seen[tr.id]})')
            seen[tr.id] = self.lines.get(traj, 0)
            trajs.append(tr)
        return Script(self.boolean(s, 'loop', w, True),
                      self.number(s, 'delay_start', w, default=0.0, minimum=0.0),
                      self.boolean(s, 'auto_start', w, True),
                      tuple(sorted(trajs, key=lambda tr: tr.id)))

    def actor(self, el, where: str) -> Actor:
        name = el.get('name')
        if not name:
            raise self.error(el, where + '/actor', '<actor> needs a name')
        w = f'{where}/actor[{name}]'
        skin = None
        sk = el.find('skin')
        if sk is not None:
            _, fname = self.child_text(sk, 'filename', f'{w}/skin', required=True)
            skin = Skin(fname, self.number(sk, 'scale', f'{w}/skin', 1.0, positive=True))
        anims = []
        for an in el.findall('animation'):
            aw = f'{w}/animation[{an.get("name", "")}]'
            if not an.get('name'):
                raise self.error(an, aw, '<animation> needs a name')
            _, fname = self.child_text(an, 'filename', aw, required=True)
            anims.append(Animation(an.get('name'), fname,
                                   self.number(an, 'scale', aw, 1.0, positive=True),
                                   self.boolean(an, 'interpolate_x', aw, False)))
        return Actor(name, self.pose(el, w), skin, tuple(anims), self.script(el, w),
                     self.lines.get(el, 0))


def parse_actors(text: str, path: str = '<string>') -> tuple[Actor, ...]:
    """The ``<actor>``s of an SDF world text (none if it has no world); ``path`` names the
    source in errors."""
    root, lines = _parse_with_lines(text, path)
    world = root.find('world') if root.tag == 'sdf' else None
    if world is None:
        return ()
    reader = _Reader(path, lines)
    where = f'/sdf/world[{world.get("name", "")}]'
    out, seen = [], {}
    for el in world.findall('actor'):
        a = reader.actor(el, where)
        if a.name in seen:
            raise reader.error(el, f'{where}/actor[{a.name}]', f'a second actor named '
                               f'{a.name!r} (the first on line {seen[a.name]})')
        seen[a.name] = a.line
        out.append(a)
    return tuple(out)
