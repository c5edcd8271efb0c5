"""The MoveIt OPW plugin's YAML parameter files (ROS-Industrial ``*_support/config/opw_parameters_*.yaml``).

They are flat: a block of seven lengths and two flow lists, under keys ending in
``geometric_parameters``, ``joint_offsets`` and ``joint_sign_corrections`` (prefixed
``kinematics_solver_`` or ``opw_kinematics_``, sometimes nested one level under the arm's name)::

    kinematics_solver_geometric_parameters:
      a1: 0.15
      ...
    kinematics_solver_joint_offsets: [0.0, 0.0, -1.57079632679, 0.0, 0.0, 3.14159265359]
    kinematics_solver_joint_sign_corrections: [1, 1, -1, -1, -1, -1]

This reader takes that form only (no PyYAML dependency for nine numbers) and says which line it
cannot read.
"""

from __future__ import annotations

import re
from pathlib import Path

from .files import InputFileError, read_input

OPW_YAML_MAX_BYTES = 2**20
"""The largest OPW parameter file read (the real ones are under 1 kB)."""

_LENGTHS = ("a1", "a2", "b", "c1", "c2", "c3", "c4")
_LINE = re.compile(r"^(?P<indent> *)(?P<key>[A-Za-z0-9_]+):(?P<value>.*)$")


def _number(text: str, where: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"{where}: not a number: {text.strip()!r}") from None


def read_opw_yaml(path) -> dict:
    """``{"a1": ..., ..., "c4": ..., "offsets": [6], "sign_corrections": [6]}`` from an OPW YAML file."""
    path = Path(path)
    try:  # the guarded open: no FIFO or device, at most OPW_YAML_MAX_BYTES (FileNotFoundError passes through)
        data = read_input(path, max_bytes=OPW_YAML_MAX_BYTES, what="YAML file of OPW parameters")
    except InputFileError as exc:
        raise ValueError(str(exc)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    lengths: dict[str, float] = {}
    lists: dict[str, list[float]] = {}
    in_lengths = False
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].rstrip()
        if not line.strip():
            continue
        where = f"{path}:{number}"
        match = _LINE.match(line)
        if not match:
            raise ValueError(f"{where}: cannot read this line of an OPW parameter file: {raw.strip()!r}")
        key, value = match["key"], match["value"].strip()
        if key.endswith("geometric_parameters"):
            in_lengths = True
            continue
        if in_lengths and key in _LENGTHS and match["indent"]:
            lengths[key] = _number(value, f"{where}: {key}")
            continue
        in_lengths = False
        for suffix, name in (("joint_offsets", "offsets"), ("joint_sign_corrections", "sign_corrections")):
            if key.endswith(suffix):
                if not (value.startswith("[") and value.endswith("]")):
                    raise ValueError(f"{where}: {key} must be a list [six numbers], got {value!r}")
                items = [v for v in value[1:-1].split(",") if v.strip()]
                lists[name] = [_number(v, f"{where}: {key}") for v in items]
    missing = [k for k in _LENGTHS if k not in lengths] + [k for k in ("offsets", "sign_corrections") if k not in lists]
    if missing:
        raise ValueError(f"{path}: not an OPW parameter file: missing {', '.join(missing)}")
    return {**lengths, **lists}
