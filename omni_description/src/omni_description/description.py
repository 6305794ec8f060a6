"""The robot_description text: omni_car.urdf.xacro expanded with the xacro Python API."""
from __future__ import annotations

from pathlib import Path

XACRO_PATH = Path(__file__).resolve().parents[2] / 'urdf' / 'omni_car.urdf.xacro'


def robot_description(path: str | Path | None = None) -> str:
    """URDF XML text of the xacro file (default: the package's omni_car.urdf.xacro)."""
    import xacro

    doc = xacro.process_file(str(path or XACRO_PATH))
    return doc.toprettyxml(indent='  ')
