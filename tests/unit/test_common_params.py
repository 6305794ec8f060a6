"""omni_common.params and omni_common.node.read_params: the one reader of every node's ~parameters.

The parameter server is a dict behind a fake rospy.get_param / has_param (monkeypatch);
rospy.logfatal is recorded, and a bad value must end the process with status 1.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import pytest
import rospy

from omni_common.node import read_params
from omni_common.param_groups import fields_of
from omni_common.params import Params, field_doc, field_range, frame, from_mapping, param
from omni_navigation.amcl.params import AmclParams
from omni_navigation.costmap.config import CostmapParams
from omni_navigation.dwa import ALIASES, DWAParams
from omni_navigation.navigation_sm_node import NavigationSmParams
from omni_sim.params import SimParams
from omni_slam.filter.params import FilterParams
from omni_slam.map_server_node import MapServerParams
from omni_slam.params import GMappingParams
from omni_slam.tour import TourParams
from omni_slam.tour_node import TourNodeParams


@dataclass(frozen=True)
class Sample:
    name: str                          # required: no default
    rate: float = 10.0                 # [Hz]
    count: int = 3
    enabled: bool = False
    limit: float | None = None         # [m] None: no limit

    def validate(self) -> None:
        if not self.rate > 0:
            raise ValueError(f"parameter ~rate={self.rate}: must be > 0")


class FakeServer:
    """The private namespace of a node on a fake parameter server."""

    def __init__(self, monkeypatch, params: dict):
        self.params = {"~" + k: v for k, v in params.items()}
        self.asked: set[str] = set()
        self.fatal: list[str] = []
        monkeypatch.setattr(rospy, "has_param", self.has_param)
        monkeypatch.setattr(rospy, "get_param", self.get_param)
        monkeypatch.setattr(rospy, "get_name", lambda: "/node_under_test")
        monkeypatch.setattr(rospy, "logfatal", lambda fmt, *a: self.fatal.append(fmt % a))

    def has_param(self, key):
        self.asked.add(key)
        return key in self.params

    def get_param(self, key, *default):
        if key in self.params:
            return self.params[key]
        if default:
            return default[0]
        raise KeyError(key)

    def read_fails(self, cls) -> str:
        """The fatal message of a read that must exit with status 1."""
        with pytest.raises(SystemExit) as exit_info:
            read_params(cls)
        assert exit_info.value.code == 1
        assert len(self.fatal) == 1
        return self.fatal[0]


def test_defaults_from_the_dataclass_and_coercion(monkeypatch):
    FakeServer(monkeypatch, {"name": "a"})
    assert read_params(Sample) == Sample("a", 10.0, 3, False, None)
    FakeServer(monkeypatch, {"name": "a", "rate": 5, "count": 7.0, "enabled": True,
                             "limit": 2, "unrelated": "ignored"})
    p = read_params(Sample)
    assert p == Sample("a", 5.0, 7, True, 2.0)
    assert isinstance(p.rate, float) and isinstance(p.limit, float) and isinstance(p.count, int)


@pytest.mark.parametrize("name,value,needle", [
    ("rate", "fast", "rate must be a number, got 'fast'"),
    ("rate", True, "rate must be a number, got True"),
    ("count", 2.5, "count must be an integer, got 2.5"),
    ("count", False, "count must be an integer, got False"),
    ("enabled", 1, "enabled must be true or false, got 1"),
    ("enabled", "true", "enabled must be true or false, got 'true'"),
    ("name", 7, "name must be a string, got 7"),
    ("limit", "far", "limit must be a number, got 'far'"),
    ("rate", -1.0, "parameter ~rate=-1.0: must be > 0"),
])
def test_bad_value_is_fatal_and_names_the_parameter(monkeypatch, name, value, needle):
    server = FakeServer(monkeypatch, {"name": "a", name: value})
    message = server.read_fails(Sample)
    assert message.startswith("/node_under_test: bad parameter: ")
    assert message.endswith(needle)


def test_a_required_parameter_missing_is_fatal(monkeypatch):
    server = FakeServer(monkeypatch, {"rate": 1.0})
    assert server.read_fails(Sample).endswith("name is required (no default)")


def test_from_mapping_aliases_and_overrides():
    assert from_mapping(Sample, {"name": "a", "hz": 4}, aliases={"hz": "rate"}).rate == 4.0
    both = from_mapping(Sample, {"name": "a", "hz": 4, "rate": 6}, aliases={"hz": "rate"})
    assert both.rate == 6.0                    # the field's own name wins over a legacy one
    assert from_mapping(Sample, {"name": "a"}, count=9).count == 9
    dwa = from_mapping(DWAParams, {"max_trans_vel": 0.4}, aliases=ALIASES)
    assert dwa.max_vel_trans == 0.4            # DWAPlannerROS's pre-Indigo name


def test_none_default_takes_the_annotated_type():
    assert from_mapping(FilterParams, {}).maxRange is None
    p = from_mapping(FilterParams, {"maxRange": 4, "maxUrange": 3.5})
    assert (p.maxRange, p.maxUrange) == (4.0, 3.5) and isinstance(p.maxRange, float)
    with pytest.raises(ValueError, match="maxUrange must be a number"):
        from_mapping(FilterParams, {"maxUrange": "far"})


def test_amcl_from_dict_is_the_same_reader():
    assert AmclParams.from_dict({"max_particles": 3000.0, "kld_err": 1}) == \
        AmclParams(max_particles=3000, kld_err=1.0)
    with pytest.raises(ValueError, match="use_map_topic must be true or false"):
        AmclParams.from_dict({"use_map_topic": "yes"})
    with pytest.raises(ValueError, match="min_particles must be an integer"):
        AmclParams.from_dict({"min_particles": 99.5})


NODE_PARAMS = [GMappingParams, AmclParams, SimParams, NavigationSmParams, TourParams,
               TourNodeParams, MapServerParams]


def _required(cls) -> dict:
    return {"tour": "/tmp/a.tour.yaml"} if cls is TourNodeParams else {}


@pytest.mark.parametrize("cls", NODE_PARAMS, ids=lambda c: c.__name__)
def test_every_node_reads_every_field_under_its_name_with_its_default(monkeypatch, cls):
    server = FakeServer(monkeypatch, _required(cls))
    p = read_params(cls)
    assert server.asked == {"~" + name for name in fields_of(cls)}
    assert p == cls(**_required(cls))


@pytest.mark.parametrize("cls,name,value,needle", [
    (GMappingParams, "particles", -3,
     "~particles = -3 is out of range: accepted an integer in [1, 10000]"),
    (GMappingParams, "sigma", "wide", "sigma must be a number, got 'wide'"),
    (AmclParams, "min_particles", -3,
     "~min_particles = -3 is out of range: accepted an integer >= 1"),
    (AmclParams, "laser_model_type", "sonar", "accepted one of likelihood_field, beam"),
    (SimParams, "scan_beams", 2,
     "~scan_beams = 2 is out of range: accepted an integer in [3, 4096]"),
    (NavigationSmParams, "loop", "yes", "loop must be true or false, got 'yes'"),
    (NavigationSmParams, "server_timeout", 0.0,
     "~server_timeout = 0.0 is out of range: accepted a finite number in [0.1, 3600] [s]"),
    (TourParams, "max_speed", 0, "~max_speed = 0.0 is out of range: accepted a finite number > 0"),
    (TourNodeParams, "rate", -3, "~rate = -3.0 is out of range: accepted a finite number > 0 [Hz]"),
    (TourNodeParams, "start_delay", math.inf,
     "~start_delay = inf is out of range: accepted a finite number >= 0 [s]"),
    (MapServerParams, "frame_id", "", "~frame_id = '' is out of range: accepted a non-empty frame"),
])
def test_every_node_stops_on_a_bad_value(monkeypatch, cls, name, value, needle):
    server = FakeServer(monkeypatch, {**_required(cls), name: value})
    assert needle in server.read_fails(cls)


def test_costmap_reader_rejects_a_string_for_a_bool():
    assert from_mapping(CostmapParams, {"rolling_window": True, "width": 3}).width == 3.0
    with pytest.raises(ValueError, match="rolling_window must be true or false"):
        from_mapping(CostmapParams, {"rolling_window": "false"})  # bool("false") was True


@dataclass(frozen=True)
class Declared(Params):
    rate: float = param(10.0, gt=0.0, le=100.0, unit="Hz")
    count: int = param(3, ge=0, le=9)
    mode: str = param("a", choices=("a", "b"))
    base: str = frame("base_link")
    limit: float | None = param(None, gt=0.0, unit="m")
    low: float = param(0.0)
    high: float = param(1.0)

    def rules(self):
        yield self.low < self.high, "low", f"< high ({self.high})"


@pytest.mark.parametrize("field,value,needle", [
    ("rate", 0.0, "~rate = 0.0 is out of range: accepted a finite number in (0, 100] [Hz]"),
    ("rate", math.inf, "~rate = inf is out of range"),
    ("rate", math.nan, "~rate = nan is out of range"),
    ("count", 10, "~count = 10 is out of range: accepted an integer in [0, 9]"),
    ("count", 2.5, "~count = 2.5: must be an integer"),
    ("count", True, "~count = True: must be an integer"),
    ("mode", "c", "~mode = 'c' is out of range: accepted one of a, b"),
    ("base", "/", "~base = '/' is out of range: accepted a non-empty frame name"),
    ("limit", -1.0, "~limit = -1.0 is out of range: accepted None or a finite number > 0 [m]"),
    ("low", 2.0, "~low = 2.0 is out of range: accepted < high (1.0)"),
])
def test_declared_ranges_name_the_field_and_what_it_accepts(field, value, needle):
    with pytest.raises(ValueError) as err:
        dataclasses.replace(Declared(), **{field: value}).validate()
    assert needle in str(err.value)


def test_declared_ranges_accept_their_bounds_and_none():
    p = Declared(rate=100.0, count=0, mode="b", base="odom", limit=None, low=-1.0)
    assert p.validate() is p
    assert Declared(limit=0.5).validate().limit == 0.5
    assert field_range(Declared, "rate").describe(float) == "a finite number in (0, 100] [Hz]"
    assert field_range(Declared, "low").describe(float) == "a finite number"


def test_a_field_keeps_its_doc_line_and_frame_takes_one_too():
    @dataclass(frozen=True)
    class Documented(Params):
        rate: float = param(5.0, gt=0.0, unit="Hz", doc="how often the loop runs")
        base: str = frame("base_link", doc="the robot's frame")
        plain: int = param(1)

    docs = {f.name: field_doc(f) for f in dataclasses.fields(Documented)}
    assert docs == {"rate": "how often the loop runs", "base": "the robot's frame", "plain": ""}
    assert field_range(Documented, "base").describe(str) == "a non-empty frame name"
    assert Documented().validate().rate == 5.0
