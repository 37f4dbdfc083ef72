"""YAML ↔ frozen-dataclass loading with errors that name the file, the key and the value.

Every YAML file of the project maps 1:1 onto a frozen dataclass. :func:`from_dict` builds the
dataclass (recursing into nested dataclass fields), rejects unknown and missing keys, and
coerces numbers, so every config loader shares one set of rules and one error style.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import os
import re
import types
import typing
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar

import yaml

T = TypeVar("T")


class ConfigError(ValueError):
    """A config file or dict is malformed; the message names the source, key and value."""


class YamlLoader(yaml.SafeLoader):
    """PyYAML's safe loader reading floats as YAML 1.2 does: ``1e9`` and ``1E-3`` are numbers
    (YAML 1.1, PyYAML's default, wants a dot and makes them strings)."""


YamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def parse_yaml(text: str) -> Any:
    """Parse YAML text with :class:`YamlLoader`."""
    return yaml.load(text, Loader=YamlLoader)


def as_number(value: Any, where: str) -> float:
    """``value`` as a finite float; booleans and strings are refused, not coerced.

    Raises:
        ConfigError: naming ``where`` and the value.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where}: expected a number, found {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(f"{where}: must be finite, found {value!r}")
    return value


def bundled_dir(name: str) -> Path:
    """The bundled ``configs`` or ``models`` directory: the package data of an installed wheel
    (``leg_env/_configs``, ``leg_env/_models``, mapped from the repository by setup.py), else
    the repository's own (a source checkout or an editable install)."""
    data = resources.files("leg_env") / f"_{name}"
    if data.is_dir():
        return Path(str(data))
    return Path(__file__).resolve().parent.parent / name


def config_dir() -> Path:
    """Directory of the bundled ``configs/`` (override with ``LEGJUMP_CONFIGS``)."""
    env = os.environ.get("LEGJUMP_CONFIGS")
    if env:
        return Path(env)
    return bundled_dir("configs")


def bundled_names(kind: str) -> list[str]:
    """Names of the YAML files in ``configs/<kind>/`` (``terrains``, ``suites``, ``robot``)."""
    return sorted(p.stem for p in (config_dir() / kind).glob("*.yaml"))


def resolve_config_file(name_or_path: str | os.PathLike, kind: str) -> Path:
    """A YAML path as given, or the bundled ``configs/<kind>/<name>.yaml``.

    Raises:
        ConfigError: if it is neither, naming the bundled choices.
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    name = str(name_or_path)
    if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.-]*", name) or ".." in name:
        raise ConfigError(
            f"unknown {kind.rstrip('s')} {name!r}: not a file, and a bundled name is a plain "
            f"name (one of {bundled_names(kind)})"
        )
    bundled = config_dir() / kind / f"{name}.yaml"
    if not bundled.is_file():
        raise ConfigError(
            f"unknown {kind.rstrip('s')} {str(name_or_path)!r}: not a file, and not one of the "
            f"bundled {kind} {bundled_names(kind)}"
        )
    return bundled


def yaml_problem(exc: yaml.YAMLError) -> str:
    """PyYAML's error on one line: the problem and where (PyYAML's own text spans several,
    with the offending line and a caret)."""
    problem = getattr(exc, "problem", None)
    mark = getattr(exc, "problem_mark", None)
    if problem is None or mark is None:
        return " ".join(str(exc).split())
    context = getattr(exc, "context", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}"
    return f"{context + ': ' if context else ''}{problem} at {where}"


def load_yaml(path: str | os.PathLike) -> dict[str, Any]:
    """Read a YAML mapping, raising :class:`ConfigError` if the file is missing or not a mapping."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such file")
    try:
        data = parse_yaml(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {yaml_problem(exc)}") from exc
    if not isinstance(data, dict):
        raise ConfigError(
            f"{path}: expected a mapping at the top level, found {type(data).__name__}"
        )
    return data


def _coerce(value: Any, hint: Any, where: str) -> Any:
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if dataclasses.is_dataclass(hint):
        return from_dict(hint, value, where)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return _coerce(value, inner[0], where)
    if hint is float:
        return as_number(value, where)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, found {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, found {value!r}")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, found {value!r}")
        return value
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, found {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(
                f"{where}: expected {len(args)} entries, found {len(value)}: {value!r}"
            )
        return tuple(_coerce(v, a, f"{where}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: expected a mapping, found {value!r}")
        return {str(k): _coerce(v, args[1], f"{where}.{k}") for k, v in value.items()}
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        try:
            return hint(value)
        except ValueError:
            names = [m.value for m in hint]
            raise ConfigError(f"{where}: expected one of {names}, found {value!r}") from None
    if typing.get_origin(hint) is typing.Literal:
        if value not in args:
            raise ConfigError(f"{where}: expected one of {list(args)}, found {value!r}")
        return value
    return value


def from_dict(cls: type[T], data: Any, source: str) -> T:
    """Build dataclass ``cls`` from a mapping, checking keys and types.

    Args:
        cls: A (frozen) dataclass type; nested dataclass fields are built recursively.
        data: The mapping read from YAML (or given by a user).
        source: Where the data came from (file name and key path), used in error messages.

    Raises:
        ConfigError: on a non-mapping, an unknown key (the valid keys are listed), a missing
            required key, or a value of the wrong type. Range checks are the dataclass's own
            ``__post_init__``; its ``ValueError`` is re-raised with ``source`` prepended.
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a mapping, found {data!r}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(f"{source}: unknown key(s) {unknown}; valid keys are {sorted(fields)}")
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for name, field in fields.items():
        if name not in data:
            no_default = field.default is dataclasses.MISSING
            if no_default and field.default_factory is dataclasses.MISSING:
                raise ConfigError(f"{source}: missing key {name!r}")
            continue
        kwargs[name] = _coerce(data[name], hints[name], f"{source}.{name}")
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except ValueError as exc:
        raise ConfigError(f"{source}: {exc}") from exc


def to_dict(obj: Any) -> Any:
    """Dataclass → plain dict/list structure suitable for YAML or JSON (tuples become lists)."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init}
    if isinstance(obj, (tuple, list)):
        return [to_dict(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_dict(v) for k, v in obj.items()}
    return obj
