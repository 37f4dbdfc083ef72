"""Each setting declared once: its meaning, unit and range as dataclass field metadata.

The config dataclasses (:class:`planners.miqcp.config.PlannerConfig`,
:class:`leg_env.env_config.EnvConfig`, the parts of :class:`leg_env.hardware.config.RigConfig`)
declare every field with :func:`setting`. Their ``__post_init__`` calls :func:`check_settings`,
which holds each value to its declared range, and ``python -m agents.settings_page`` writes the
reference of every key, ``docs/settings.md``, from the same declarations. What relates two
fields (``max_jumps <= jump_limit``) stays in the class's own ``__post_init__``.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

_ONE_SIDED = re.compile(r"(>=|>|<=|<) (-?[0-9.e+-]+)")
_INTERVAL = re.compile(r"([\[(])(-?[0-9.e+-]+), (-?[0-9.e+-]+)([\])])")


@dataclass(frozen=True)
class Range:
    """A set of numbers: ``>= 1``, ``> 0``, ``[0, 1)``, ``(0, 0.01]``; ``text`` as written."""

    text: str
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False

    @classmethod
    def parse(cls, text: str) -> Range:
        """The range ``text`` writes.

        Raises:
            ValueError: on text that is neither ``OP NUMBER`` nor an interval.
        """
        if m := _ONE_SIDED.fullmatch(text):
            op, x = m.group(1), float(m.group(2))
            if op.startswith(">"):
                return cls(text, lo=x, lo_open=op == ">")
            return cls(text, hi=x, hi_open=op == "<")
        if m := _INTERVAL.fullmatch(text):
            lo, hi = float(m.group(2)), float(m.group(3))
            return cls(text, lo, hi, m.group(1) == "(", m.group(4) == ")")
        raise ValueError(f"range {text!r}: expected '>= x', '> x', '<= x', '< x' or '[a, b)'")

    def holds(self, value: float) -> bool:
        above = value > self.lo if self.lo_open else value >= self.lo
        below = value < self.hi if self.hi_open else value <= self.hi
        return above and below

    @property
    def phrase(self) -> str:
        """``>= 1``, or ``in [0, 1)`` for an interval: what an error says the value must be."""
        return self.text if _ONE_SIDED.fullmatch(self.text) else f"in {self.text}"


def setting(
    doc: str,
    *,
    unit: str | None = None,
    range: str | None = None,
    most: int | None = None,
    choices: tuple[str, ...] | None = None,
    ordered: bool = False,
    default: Any = dataclasses.MISSING,
) -> Any:
    """A dataclass field with its declaration.

    Args:
        doc: what the setting means and why, in a sentence or two.
        unit: its unit (``m``, ``s``, ``N m s/rad``); None for a count or a share.
        range: the values it may take (:class:`Range` text), each entry's for a list.
        most: the largest value it may take: the size beyond which a model no longer fits a
            workstation's memory and time (reported apart from ``range``).
        choices: the strings it may be.
        ordered: a ``[lower, upper]`` pair that needs lower < upper.
        default: the value where a file leaves the key out.
    """
    meta = {"doc": doc, "unit": unit, "most": most, "choices": choices, "ordered": ordered}
    meta["range"] = Range.parse(range) if range is not None else None
    return dataclasses.field(default=default, metadata=meta)


def declared(cls: type) -> Iterator[dataclasses.Field]:
    """The fields of config dataclass ``cls``, each declared by :func:`setting`.

    Raises:
        TypeError: naming a field that is not.
    """
    for f in dataclasses.fields(cls):
        if "doc" not in f.metadata:
            raise TypeError(f"{cls.__name__}.{f.name} is not declared with setting()")
        yield f


def _shown(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def check_settings(obj: Any, prefix: str = "") -> None:
    """Hold every field of config dataclass ``obj`` to its declaration: a finite number in its
    range (each entry of a list), at most ``most``, one of ``choices``, lower < upper.

    Args:
        obj: the dataclass instance (``self`` in ``__post_init__``).
        prefix: put before each field's name in the errors (``"controller."``).

    Raises:
        ValueError: one line naming the first field out of its declaration and its value.
    """
    for f in declared(type(obj)):
        value, meta, name = getattr(obj, f.name), f.metadata, prefix + f.name
        if value is None or dataclasses.is_dataclass(value) or isinstance(value, dict):
            continue
        if meta["choices"] is not None and value not in meta["choices"]:
            raise ValueError(f"{name} must be one of {list(meta['choices'])}, found {value!r}")
        entries = value if isinstance(value, tuple) else (value,)
        numbers = [v for v in entries if isinstance(v, (int, float)) and not isinstance(v, bool)]
        if any(isinstance(v, float) and not math.isfinite(v) for v in numbers):
            raise ValueError(f"{name} must be finite, found {_shown(value)}")
        span = meta["range"]
        if span is not None and not all(span.holds(v) for v in numbers):
            unit = f" {meta['unit']}" if meta["unit"] else ""
            null = " or null" if "None" in str(f.type) else ""
            raise ValueError(f"{name} must be {span.phrase}{unit}{null}, found {_shown(value)}")
        if meta["most"] is not None and value > meta["most"]:
            raise ValueError(f"{name} must be <= {meta['most']}, found {value}")
        if meta["ordered"] and not value[0] < value[1]:
            raise ValueError(f"{name} needs lower < upper, found {list(value)}")
