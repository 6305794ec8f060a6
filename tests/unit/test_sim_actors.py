"""omni_sim.actors and omni_sim.actor_motion: SDF <actor> parsing (defaults, errors with their
line) and the pose at a sim time against closed forms (Catmull-Rom, smoothstep), scipy's
Hermite spline and Slerp, and the script's delay, loop and start rules."""
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline
from scipy.spatial.transform import Rotation, Slerp

from omni_sim.actor_motion import ActorMotion, euler_from_quaternion, quaternion_from_rpy
from omni_sim.actors import ActorError, parse_actors
from omni_sim.sdf_world import distance_to_walls, load_world, world_footprints


def world(actors: str) -> str:
    return (f'<?xml version="1.0"?>\n<sdf version="1.6">\n<world name="w">\n{actors}'
            f'</world>\n</sdf>\n')


def walker(waypoints, script='', tension='', name='a', pose='9 9 0 0 0 0', tid=0, more=''):
    """An actor with one trajectory; ``waypoints`` (time, x, y, yaw)."""
    wps = ''.join(f'<waypoint><time>{t}</time><pose>{x} {y} 0 0 0 {yaw}</pose></waypoint>\n'
                  for t, x, y, yaw in waypoints)
    ten = f' tension="{tension}"' if tension != '' else ''
    return (f'<actor name="{name}"><pose>{pose}</pose>\n<script>{script}\n'
            f'<trajectory id="{tid}" type="walk"{ten}>\n{wps}</trajectory>{more}\n'
            f'</script></actor>\n')


def motion(text: str) -> ActorMotion:
    (actor,) = parse_actors(world(text), 'test.world')
    return ActorMotion(actor)


def xy(m: ActorMotion, t, play_start=0.0) -> np.ndarray:
    return np.asarray(m.pose_at(t, play_start)[0])[:2]


def yaw(m: ActorMotion, t) -> float:
    return float(euler_from_quaternion(m.pose_at(t)[1])[0, 2])


# ----------------------------------------------------------------------------------- parsing

def test_defaults_as_the_sdf_spec():
    (a,) = parse_actors(world('<actor name="p"><skin><filename>walk.dae</filename></skin>'
                              '<animation name="walking"><filename>walk.dae</filename>'
                              '</animation><script><trajectory id="3" type="walking">'
                              '<waypoint><time>1</time><pose>1 2 0 0 0 0</pose></waypoint>'
                              '</trajectory></script></actor>\n'))
    assert (a.script.loop, a.script.delay_start, a.script.auto_start) == (True, 0.0, True)
    assert a.skin.filename == 'walk.dae' and a.skin.scale == 1.0
    assert a.animations[0].name == 'walking' and a.animations[0].interpolate_x is False
    tr = a.script.trajectories[0]
    assert (tr.id, tr.type, tr.tension, tr.duration) == (3, 'walking', 0.0, 1.0)
    assert a.pose == (0.0,) * 6 and a.line == 4


def test_trajectories_in_id_order_and_waypoints_in_time_order():
    text = (walker([(2, 5, 0, 0), (0, 4, 0, 0)], tid=7)
            .replace('</script>', '<trajectory id="2" type="x"><waypoint><time>3</time>'
                     '<pose>1 0 0 0 0 0</pose></waypoint></trajectory></script>'))
    (a,) = parse_actors(world(text))
    assert [tr.id for tr in a.script.trajectories] == [2, 7]
    assert [w.time for w in a.script.trajectories[1].waypoints] == [0.0, 2.0]
    assert a.script.length == 5.0


@pytest.mark.parametrize('bad, line, where, what', [
    ('<actor><script/></actor>', 4, '/sdf/world[w]/actor', 'needs a name'),
    (walker([(0, 0, 0, 0)], script='<loop>yes</loop>'), 5, 'actor[a]/script/loop',
     'not a bool'),
    (walker([(0, 0, 0, 0)], script='<delay_start>-1</delay_start>'), 5,
     'actor[a]/script/delay_start', '>= 0'),
    (walker([('x', 0, 0, 0)]), 7, 'trajectory[0]/waypoint[0]/time', 'not a number'),
    (walker([(0, 0, 0, 0), (1, 0, 0, 0), (1, 2, 0, 0)]), 9, 'trajectory[0]/waypoint[2]',
     'time 1 (the first on line 8)'),
    (walker([(0, 0, 0, 0)]).replace('0 0 0 0 0 0</pose></waypoint>', '0 0</pose></waypoint>'),
     7, 'waypoint[0]/pose', 'needs 6 finite numbers'),
    (walker([(0, 0, 0, 0)]).replace('<pose>0 0 0 0 0 0</pose></waypoint>', '</waypoint>'),
     7, 'waypoint[0]', 'missing <pose>'),
    (walker([]), 6, 'script/trajectory[0]', 'without <waypoint>s'),
    (walker([(0, 0, 0, 0)], tension='soft'), 6, 'script/trajectory', 'tension a number'),
    (walker([(0, 0, 0, 0)]).replace(' type="walk"', ''), 6, 'script/trajectory',
     'needs the attribute type'),
    (walker([(0, 0, 0, 0)], more='\n<trajectory id="0" type="b"><waypoint><time>0</time>'
     '<pose>0 0 0 0 0 0</pose></waypoint></trajectory>'), 9, 'trajectory[0]',
     'a second trajectory with id 0 (the first on line 6)'),
    (walker([(0, 0, 0, 0)]) + walker([(0, 0, 0, 0)]), 10, 'actor[a]', 'a second actor'),
    ('<actor name="s"><skin><filename>m.dae</filename><scale>0</scale></skin></actor>', 4,
     'actor[s]/skin/scale', '> 0'),
    ('<actor name="s"><pose relative_to="x">0 0 0 0 0 0</pose></actor>', 4, 'actor[s]/pose',
     'relative_to'),
])
def test_a_bad_element_names_its_line_and_path(bad, line, where, what):
    with pytest.raises(ActorError) as e:
        parse_actors(world(bad), 'bad.world')
    msg = str(e.value)
    assert msg.startswith(f'bad.world:{line}: ') and where in msg and what in msg, msg


def test_not_well_formed_xml_names_its_line():
    with pytest.raises(ActorError, match=r'^x.world:3: not well-formed'):
        parse_actors('<sdf>\n<world name="w">\n<actor name="a"></world></sdf>', 'x.world')


# ----------------------------------------------------------------------------------- motion

def catmull_rom(p0, p1, p2, p3, u):
    """The classical uniform Catmull-Rom segment from p1 to p2 (tension 0)."""
    p0, p1, p2, p3 = map(np.asarray, (p0, p1, p2, p3))
    return 0.5 * (2 * p1 + (p2 - p0) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u ** 2
                  + (3 * p1 - p0 - 3 * p2 + p3) * u ** 3)


PTS = [(0.0, 0.0), (1.0, 0.0), (2.0, 1.0), (4.0, 1.0), (5.0, 3.0)]


def test_interior_segment_is_catmull_rom_at_tension_0():
    m = motion(walker([(2 * i, x, y, 0) for i, (x, y) in enumerate(PTS)]))
    for u in (0.0, 0.25, 0.5, 0.9):
        assert np.allclose(xy(m, 2 * (1 + u)), catmull_rom(*PTS[0:4], u), atol=1e-12)
        assert np.allclose(xy(m, 2 * (2 + u)), catmull_rom(*PTS[1:5], u), atol=1e-12)


def test_open_ends_against_scipy_hermite():
    """Uniform times: tangent (p[i+1]-p[i-1])/2 inside, the end segment's /2 at open ends."""
    p = np.array(PTS)
    d = np.vstack([(p[1] - p[0]) / 2, (p[2:] - p[:-2]) / 2, (p[-1] - p[-2]) / 2])
    ref = CubicHermiteSpline(np.arange(5.0), p, d)          # per-second derivative, dt = 1
    m = motion(walker([(i, x, y, 0) for i, (x, y) in enumerate(PTS)],
                      script='<loop>false</loop>'))             # looping, 4 s would be 0 s
    ts = np.linspace(0.0, 4.0, 41)
    assert np.allclose(m.poses_at(ts)[0][:, :2], ref(ts), atol=1e-12)


def test_tension_scales_the_tangents_and_1_walks_straight_with_smoothstep():
    m = motion(walker([(i, x, y, 0) for i, (x, y) in enumerate(PTS)], tension=1))
    for u in (0.2, 0.5, 0.7):
        s = 3 * u ** 2 - 2 * u ** 3
        assert np.allclose(xy(m, 1 + u), np.add(PTS[1], s * np.subtract(PTS[2], PTS[1])))
    half = motion(walker([(i, x, y, 0) for i, (x, y) in enumerate(PTS)], tension=0.5,
                         script='<loop>false</loop>'))
    p = np.array(PTS)
    d = 0.5 * np.vstack([(p[1] - p[0]) / 2, (p[2:] - p[:-2]) / 2, (p[-1] - p[-2]) / 2])
    ts = np.linspace(0.0, 4.0, 17)
    assert np.allclose(half.poses_at(ts)[0][:, :2], CubicHermiteSpline(np.arange(5.0), p, d)(ts))


def test_closed_trajectory_wraps_its_end_tangents():
    """First == last position: the start tangent is (p[1] - p[-2]) / 2 and the end's the same."""
    ring = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (0.0, 0.0)]
    m = motion(walker([(i, x, y, 0) for i, (x, y) in enumerate(ring)]))
    assert np.allclose(xy(m, 0.5), catmull_rom(ring[3], *ring[0:3], 0.5))
    assert np.allclose(xy(m, 3.5), catmull_rom(*ring[2:5], ring[1], 0.5))


def test_uneven_times_keep_the_tangent_per_segment_parameter():
    """gz-math's tangents are per segment parameter u, not per second: a slow second segment
    keeps the same tangent, so the actor's speed jumps at the waypoint."""
    m = motion(walker([(0, 0, 0, 0), (1, 1, 0, 0), (3, 2, 0, 0)]))
    v_in = (xy(m, 1.0) - xy(m, 1.0 - 1e-6))[0] / 1e-6
    v_out = (xy(m, 1.0 + 1e-6) - xy(m, 1.0))[0] / 1e-6
    assert v_in == pytest.approx(1.0, rel=1e-4) and v_out == pytest.approx(0.5, rel=1e-4)


def test_heading_slerps_the_short_way():
    m = motion(walker([(0, 0, 0, 0), (2, 1, 0, 1.5708), (4, 2, 0, 3.0), (6, 3, 0, -3.0)]))
    key = Rotation.from_euler('z', [0.0, 1.5708, 3.0, -3.0])
    ref = Slerp([0.0, 2.0, 4.0, 6.0], key)
    for t in (0.5, 1.0, 3.3, 5.0):
        q = m.pose_at(t)[1]
        assert abs(np.dot(q, ref([t]).as_quat()[0])) == pytest.approx(1.0, abs=1e-9)
    assert abs(yaw(m, 5.0)) == pytest.approx(math.pi, abs=1e-9)     # through pi, not 0


def test_squad_when_every_euler_angle_changes():
    """Roll, pitch and yaw all change by >= 0.16 rad: squad; it meets the keyframes, stays a
    unit quaternion and leaves the slerp's great circle."""
    wps = ''.join(f'<waypoint><time>{t}</time><pose>{t} 0 0 {r} {r} {r}</pose></waypoint>'
                  for t, r in ((0, 0.0), (1, 0.4), (2, 1.0), (3, 1.2)))
    m = motion(f'<actor name="a"><script><trajectory id="0" type="t">{wps}</trajectory>'
               f'</script></actor>\n')
    for t, r in ((1, 0.4), (2, 1.0)):
        assert np.allclose(m.pose_at(t)[1], quaternion_from_rpy([r, r, r])[0], atol=1e-12)
    q = np.array(m.pose_at(1.5)[1])
    ref = Slerp([1.0, 2.0], Rotation.from_euler('xyz', [[0.4] * 3, [1.0] * 3]))([1.5])
    assert np.linalg.norm(q) == pytest.approx(1.0)
    assert 1e-4 < 1.0 - abs(np.dot(q, ref.as_quat()[0])) < 1e-2


def test_delay_then_loop_waits_at_the_first_pose_before_each_cycle():
    m = motion(walker([(0, 0, 0, 0), (2, 2, 0, 0)], script='<delay_start>1.5</delay_start>'))
    assert np.allclose(xy(m, 1.0), (9, 9))                       # its <pose>, before the delay
    assert np.allclose(xy(m, 1.5), (0, 0))
    assert np.allclose(xy(m, 2.5), (1, 0))                       # the middle of the walk
    assert np.allclose(xy(m, 3.5 + 1.0), (0, 0))                 # waiting again (1.5 s)
    period = 2.0 + 1.5
    for t in (1.7, 2.2, 3.1):
        assert np.allclose(xy(m, t + 3 * period), xy(m, t), atol=1e-9)


def test_loop_without_delay_wraps_over_the_script_length():
    m = motion(walker([(0, 0, 0, 0), (1, 1, 0, 0), (3, 1, 2, 0)]))
    for t in (0.3, 1.0, 2.4):
        assert np.allclose(xy(m, t + 3.0), xy(m, t)) and np.allclose(xy(m, t + 30.0), xy(m, t))


def test_without_loop_the_last_pose_stays():
    m = motion(walker([(0, 0, 0, 0), (1, 1, 0, 0), (3, 1, 2, 0)], script='<loop>false</loop>'))
    assert np.allclose(xy(m, 3.0), (1, 2)) and np.allclose(xy(m, 50.0), (1, 2))


def test_auto_start_false_stands_at_its_pose_until_played():
    m = motion(walker([(0, 0, 0, 0), (2, 2, 0, 0)], script='<auto_start>false</auto_start>'))
    assert not m.actor.script.auto_start
    assert np.allclose(xy(m, 5.0, play_start=None), (9, 9))
    assert np.allclose(xy(m, 5.0, play_start=4.0), catmull_rom((0, 0), (0, 0), (2, 0),
                                                               (2, 0), 0.5))


def test_trajectories_play_in_id_order_and_jump_between():
    """id 1 (0..2 s) then id 5 (2..4 s); a first waypoint at 1 s is taken as reached at 0."""
    text = walker([(0, 0, 0, 0), (2, 2, 0, 0)], tid=1).replace(
        '</script>', '<trajectory id="5" type="w"><waypoint><time>1</time><pose>0 5 0 0 0 0'
        '</pose></waypoint><waypoint><time>2</time><pose>2 5 0 0 0 0</pose></waypoint>'
        '</trajectory></script>')
    m = motion(text)
    assert m.length == 4.0
    assert np.allclose(xy(m, 2.0), (2, 0))                     # the boundary: the earlier one
    assert np.allclose(xy(m, 2.0 + 1e-9), (0, 5), atol=1e-6)   # then a jump
    assert np.allclose(xy(m, 3.0), (1, 5))                     # 0..2 s over 2 m, not 1..2 s


def test_an_actor_without_trajectories_stands_still():
    (a,) = parse_actors(world('<actor name="s"><pose>1 2 0 0 0 0.5</pose></actor>\n'))
    m = ActorMotion(a)
    assert np.allclose(m.pose_at(7.0)[0], (1, 2, 0)) and yaw(m, 7.0) == pytest.approx(0.5)


def test_one_evaluation_is_cheap():
    import timeit
    m = motion(walker([(i, x, y, 0) for i, (x, y) in enumerate(PTS)]))
    per_call = min(timeit.repeat(lambda: m.pose_at(2.7), number=2000, repeat=3)) / 2000
    assert per_call < 200e-6, f'{per_call * 1e6:.1f} us per pose'


# ----------------------------------------------------------------------- worlds/maze_walkers

REPO = Path(__file__).resolve().parents[2]
WORLDS = REPO / 'worlds'
NAMES = ['walker_centre', 'walker_southeast', 'walker_uroom']


def maze_walkers():
    path = WORLDS / 'maze_walkers.world'
    return load_world(path), parse_actors(path.read_text(), str(path))


def one_cycle(actor, step):
    """(times [s], (N, 2) xy [m]) every ``step`` over the second cycle (delay + script)."""
    m = ActorMotion(actor)
    period = m.length + m.delay
    ts = np.arange(period, 2 * period, step)
    return ts, m.poses_at(ts)[0][:, :2]


@pytest.fixture(scope='module')
def patrol():
    """(8, 2) waypoints [m] of worlds/maze.waypoints.yaml and (N, 2) points [m] of the global
    planner's routes between consecutive ones (8 -> 1 closing the loop): the omni profile's
    planner and parameters on maps/maze.yaml, its global costmap without the lidar's layer."""
    import yaml

    from omni_common.params import from_mapping
    from omni_common.waypoints import load_waypoints
    from omni_navigation.costmap import build_costmap
    from omni_navigation.planner import GlobalPlanner, GlobalPlannerParams
    from omni_slam.io.map_files import load_map
    config = REPO / 'omni_navigation' / 'config' / 'omni'
    costmap = yaml.safe_load((config / 'costmap_common_params.yaml').read_text())
    costmap.update(yaml.safe_load((config / 'global_costmap_params.yaml').read_text())
                   ['global_costmap'])
    costmap['plugins'] = [p for p in costmap['plugins'] if p['name'] != 'obstacle_layer']
    _, layered = build_costmap(costmap)
    grid = load_map(REPO / 'maps' / 'maze.yaml')
    layered.layer('static_layer').set_map(grid.data, grid.resolution, *grid.origin[:2])
    layered.update_map(0.0, 0.0, 0.0)
    move_base = yaml.safe_load((config / 'move_base_params.yaml').read_text())
    planner = GlobalPlanner(from_mapping(GlobalPlannerParams, move_base['GlobalPlanner']))
    goals = np.array([(w.x, w.y) for w in load_waypoints(WORLDS / 'maze.waypoints.yaml')])
    routes = []
    for a, b in zip(goals, np.roll(goals, -1, axis=0), strict=True):
        plan = planner.make_plan(layered.master, (*a, 0.0), (*b, 0.0))
        assert plan.ok, (a, b, plan.reason)
        routes.append(plan.poses[:, :2])
    return goals, np.vstack(routes)


def test_maze_walkers_is_the_maze_with_three_looping_walkers():
    world, actors = maze_walkers()
    maze = load_world(WORLDS / 'maze.world').collisions
    assert [(c.model, c.link, c.kind, c.size) for c in world.collisions] == \
        [(c.model, c.link, c.kind, c.size) for c in maze]
    assert all(np.array_equal(a.transform, b.transform) for a, b in zip(world.collisions, maze,
                                                                         strict=True))
    assert [a.name for a in actors] == NAMES
    assert all(a.script.loop and a.script.auto_start for a in actors)
    assert [a.body_size for a in actors] == [(0.25, 1.7)] * 3


def test_maze_walkers_keep_clear_of_the_walls_and_the_spawn():
    """Every 0.1 s over two laps, the walker's cylinder stays >= 0.1 m from every wall of the
    world's own parsed geometry, and >= 0.3 m from the robot's outline at the spawn (0, 0)."""
    from omni_description.geometry import load_geometry
    world, actors = maze_walkers()
    walls = world_footprints(world)
    outline = load_geometry().outline()
    for a in actors:
        m = ActorMotion(a)
        ts = np.arange(0.0, 2 * (m.length + m.delay), 0.1)
        xy_ = m.poses_at(ts)[0][:, :2]
        radius = a.body_size[0]
        gap = distance_to_walls(walls, xy_) - radius
        assert gap.min() >= 0.1, (a.name, gap.min(), xy_[np.argmin(gap)])
        spawn = np.min(np.linalg.norm(outline[None, :, :] - xy_[:, None, :], axis=2)) - radius
        assert spawn >= 0.3, (a.name, spawn)


def test_maze_walkers_speeds():
    """Cruise speed (the median while moving, > 0.05 m/s) as the file's comment gives it, in
    0.5 .. 1.2 m/s, and never above 1.2 m/s on the spline (sampled every 0.01 s)."""
    _, actors = maze_walkers()
    cruise = {}
    for a in actors:
        ts, xy_ = one_cycle(a, 0.01)
        v = np.linalg.norm(np.diff(xy_, axis=0), axis=1) / 0.01
        assert v.max() <= 1.2 + 1e-3, (a.name, v.max())
        cruise[a.name] = float(np.median(v[v > 0.05]))
    assert cruise == pytest.approx({'walker_centre': 0.8, 'walker_southeast': 0.6,
                                    'walker_uroom': 0.9}, abs=0.01)
    assert all(0.5 <= c <= 1.2 for c in cruise.values()), cruise


def test_maze_walkers_keep_off_the_waypoints(patrol):
    """Every 0.01 s of a cycle, each walker's centre stays >= 0.6 m from every waypoint."""
    goals, _ = patrol
    _, actors = maze_walkers()
    for a in actors:
        _, xy_ = one_cycle(a, 0.01)
        d = np.linalg.norm(xy_[:, None, :] - goals[None, :, :], axis=2)
        assert d.min() >= 0.6, (a.name, d.min(), xy_[np.unravel_index(np.argmin(d), d.shape)[0]])


def test_maze_walkers_cross_the_routes_and_wait_off_them(patrol):
    """Sampled every 0.05 s over a cycle (delay_start included): each walker's centre comes
    within 0.1 m of a planned route (it crosses one), and is within 0.5 m of one for at most
    30 % of the cycle; it waits (>= 5 s below 0.05 m/s) farther than 1 m from every route,
    slowing that much nearer to one only to turn (<= 0.5 s a cycle)."""
    _, route = patrol
    _, actors = maze_walkers()
    for a in actors:
        _, xy_ = one_cycle(a, 0.05)
        d = np.min(np.linalg.norm(xy_[:, None, :] - route[None, :, :], axis=2), axis=1)
        assert d.min() <= 0.1, (a.name, d.min())
        assert np.mean(d <= 0.5) <= 0.3, (a.name, np.mean(d <= 0.5))
        still = np.r_[False, np.linalg.norm(np.diff(xy_, axis=0), axis=1) / 0.05 < 0.05]
        near = still & (d <= 1.0)
        assert still.sum() * 0.05 >= 5.0 and near.sum() * 0.05 <= 0.5, (a.name, xy_[near])
