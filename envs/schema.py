"""Config fields that declare their own checks, and the one validator that applies them.

Every config dataclass of the project (the scenario, the algorithms, training, evaluation) declares
its constraints where the field is defined, with :func:`param`; :func:`apply` merges a mapping of
user values into a dataclass instance (type checks, unknown keys, nested sections, the rules of the
values it sets) and :func:`validate` checks every declared rule (also of values set in code). Errors are one line naming the full key::

    env.n_robots: must be >= 1, got 0
    env.decision.offer: 'best' not allowed (allowed: eta, priority, mixed)
    algo.lr: must be in [1e-07, 1.0], got 3

No torch here: the simulator's config uses it too.
"""

from __future__ import annotations

import copy
import dataclasses
import types
import typing
from dataclasses import dataclass
from typing import Any, Mapping, TypeVar

T = TypeVar("T")


class ConfigError(ValueError):
    """A config value is unknown or out of range; the message names the full key."""


@dataclass(frozen=True)
class Rule:
    """What a field allows: a closed or open interval (either end optional) and/or a set of choices."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] = ()
    noun: str = ""  # how the value is named in the message ("an integer" -> "must be an integer >= 1")

    def allows(self, value: Any) -> bool:
        if self.choices:
            return value in self.choices
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            return False
        return self.high is None or (value < self.high if self.high_open else value <= self.high)

    def describe(self) -> str:
        """The allowed values as the message says them: ``>= 1``, ``in [0, 1)``, ``> 0``."""
        if self.low is not None and self.high is not None:
            bound = f"in {'(' if self.low_open else '['}{self.low}, {self.high}{')' if self.high_open else ']'}"
        elif self.low is not None:
            bound = f"{'>' if self.low_open else '>='} {self.low}"
        else:
            bound = f"{'<' if self.high_open else '<='} {self.high}"
        return f"{self.noun} {bound}" if self.noun else bound

    def message(self, key: str, value: Any, nullable: bool = False) -> str:
        if self.choices:
            return f"{key}: {value!r} not allowed (allowed: {', '.join(self.choices)})"
        return f"{key}: must be {self.describe()}{' or null' if nullable else ''}, got {value!r}"


def param(
    default: Any,
    *,
    ge: float | None = None,
    gt: float | None = None,
    le: float | None = None,
    lt: float | None = None,
    choices: tuple[str, ...] = (),
    noun: str = "",
) -> Any:
    """A dataclass field with a default and the values it allows (``ge``/``gt``: lower bound,
    closed/open; ``le``/``lt``: upper bound; ``choices``: allowed strings)."""
    if ge is not None and gt is not None or le is not None and lt is not None:
        raise TypeError("param: give at most one lower bound (ge | gt) and one upper bound (le | lt)")
    rule = Rule(
        low=ge if gt is None else gt,
        high=le if lt is None else lt,
        low_open=gt is not None,
        high_open=lt is not None,
        choices=tuple(choices),
        noun=noun,
    )
    return dataclasses.field(default=default, metadata={"rule": rule})


def section(factory: type) -> Any:
    """A nested config section (a dataclass field holding another config dataclass)."""
    return dataclasses.field(default_factory=factory)


def _join(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def _kind(hint: Any) -> tuple[type, bool]:
    """The scalar type of a field annotation and whether ``None`` is allowed."""
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType) and type(None) in args:
        (inner,) = [a for a in args if a is not type(None)]
        return inner, True
    return hint, False


_TYPE_WORDS = {bool: "true or false", int: "int", float: "float", str: "str"}


def _coerce(value: Any, kind: type, nullable: bool, key: str) -> Any:
    """Check a YAML / command-line scalar against the field's type; ints are accepted as floats."""
    if value is None and nullable:
        return None
    ok = isinstance(value, float | int) and not isinstance(value, bool) if kind is float else (
        isinstance(value, kind) and (kind is bool or not isinstance(value, bool))
    )
    if not ok:
        word = _TYPE_WORDS.get(kind, kind.__name__) + (" or null" if nullable else "")
        raise ConfigError(f"{key}: must be {word}, got {value!r}")
    return float(value) if kind is float else value


def apply(obj: T, updates: Mapping[str, Any], prefix: str) -> T:
    """Set ``updates`` (nested sections as mappings) on the config dataclass ``obj`` in place,
    checking names, types and the rules of the fields set."""
    fields = {f.name: f for f in dataclasses.fields(obj)}
    hints = typing.get_type_hints(type(obj))
    for name, value in updates.items():
        key = _join(prefix, name)
        if name not in fields:
            raise ConfigError(f"{key}: unknown field (allowed: {', '.join(fields)})")
        current = getattr(obj, name)
        if dataclasses.is_dataclass(current):
            if not isinstance(value, Mapping):
                raise ConfigError(f"{key}: must be a mapping of {', '.join(f.name for f in dataclasses.fields(current))}")
            apply(current, value, key)
        else:
            kind, nullable = _kind(hints[name])
            coerced = _coerce(value, kind, nullable, key)
            _check_rule(fields[name], nullable, value, key)  # the message quotes the value as given
            setattr(obj, name, coerced)
    return obj


def validate(obj: T, prefix: str) -> T:
    """Check every declared rule of ``obj`` and its sections; raise :class:`ConfigError` naming the
    first field whose value is not allowed."""
    hints = typing.get_type_hints(type(obj))
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        key = _join(prefix, f.name)
        if dataclasses.is_dataclass(value):
            validate(value, key)
            continue
        _check_rule(f, _kind(hints[f.name])[1], value, key)
    return obj


def _check_rule(f: dataclasses.Field, nullable: bool, value: Any, key: str) -> None:
    rule = f.metadata.get("rule")
    if rule is not None and not (value is None and nullable) and not rule.allows(value):
        raise ConfigError(rule.message(key, value, nullable))


def check_value(cls: type, name: str, value: Any, key: str) -> Any:
    """One value of field ``name`` of the config dataclass ``cls``, type- and rule-checked under
    ``key`` (for a setting that lives outside its dataclass's section, such as the top-level seed)."""
    f = next(f for f in dataclasses.fields(cls) if f.name == name)
    kind, nullable = _kind(typing.get_type_hints(cls)[name])
    coerced = _coerce(value, kind, nullable, key)
    _check_rule(f, nullable, value, key)
    return coerced


def build(cls: type[T], updates: Mapping[str, Any], prefix: str, base: T | None = None) -> T:
    """A validated instance of the config dataclass ``cls``: its defaults (or a copy of ``base``)
    with ``updates`` applied."""
    obj = cls() if base is None else copy.deepcopy(base)
    return validate(apply(obj, updates, prefix), prefix)
