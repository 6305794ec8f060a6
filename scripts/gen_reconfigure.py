"""Generate the dynamic_reconfigure modules of the workspace's nodes, as catkin would.

Usage: ``python scripts/gen_reconfigure.py OUT_DIR`` (run by ``scripts/setup``).

For each ReconfigureSpec of the packages below (``SPECS`` of each module), dynamic_reconfigure's
own generator (``parameter_generator_catkin``, the one a package's ``cfg/*.cfg`` calls in a catkin
build) writes ``OUT_DIR/<package>/cfg/<Name>Config.py``; a file is rewritten only when its text
changes, so a second run changes nothing. Exit status 1 with a message when the generator or its
templates (Debian's libdynamic-reconfigure-config-init-mutex-dev) are missing.
"""
from __future__ import annotations

import contextlib
import importlib
import io
import os
import re
import sys
import tempfile
from pathlib import Path

SPEC_MODULES = ("omni_navigation.reconfigure", "omni_slam.reconfigure")
TEMPLATES = Path("/usr/share/dynamic_reconfigure")  # dynamic_reconfigure's package dir


@contextlib.contextmanager
def _argv(args):
    """parameter_generator_catkin reads its output folders from sys.argv."""
    saved = sys.argv
    sys.argv = args
    try:
        yield
    finally:
        sys.argv = saved


def _const_name(param: str, value) -> str:
    return re.sub(r"\W", "_", f"{param}_{value}")


def generate_text(spec) -> str:
    """The text of ``<Name>Config.py`` for one spec."""
    from dynamic_reconfigure import parameter_generator_catkin as pgc
    with tempfile.TemporaryDirectory() as tmp:
        args = [f"{spec.name}.cfg", str(TEMPLATES), tmp, os.path.join(tmp, "cpp"),
                os.path.join(tmp, "py")]
        with _argv(args), contextlib.redirect_stdout(io.StringIO()):
            gen = pgc.ParameterGenerator()
            for p in spec.parameters():
                edit = ""
                if p["choices"]:
                    edit = gen.enum([gen.const(_const_name(p["name"], c), p["type"], c, str(c))
                                     for c in p["choices"]], f"accepted {p['name']} values")
                kwargs = {k: p[k] for k in ("min", "max") if p[k] is not None}
                gen.add(p["name"], p["type"], p["level"], p["description"], p["default"],
                        edit_method=edit, **kwargs)
            gen.generate(spec.package, spec.node or spec.package, spec.name)
        return (Path(tmp) / "py" / "cfg" / f"{spec.name}Config.py").read_text()


def _write_if_changed(path: Path, text: str) -> bool:
    if path.exists() and path.read_text() == text:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return True


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    out = Path(args[0])
    if not (TEMPLATES / "templates" / "ConfigType.py.template").exists():
        print(f"gen_reconfigure: {TEMPLATES}/templates missing: install Debian's "
              "libdynamic-reconfigure-config-init-mutex-dev (scripts/setup does)", file=sys.stderr)
        return 1
    specs = [s for m in SPEC_MODULES for s in importlib.import_module(m).SPECS]
    written = []
    for spec in specs:
        pkg = out / spec.package
        for init in (pkg / "__init__.py", pkg / "cfg" / "__init__.py"):
            _write_if_changed(init, "")
        if _write_if_changed(pkg / "cfg" / f"{spec.name}Config.py", generate_text(spec)):
            written.append(spec.module)
    if written:
        print(f"gen_reconfigure: wrote {', '.join(written)} in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
