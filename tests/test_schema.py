from dataclasses import dataclass

import pytest

from arl.envs.schema import ConfigError, Rule, apply, build, check_value, param, section, validate
from arl.registry import algorithm_config


@dataclass
class Inner:
    rate: float = param(0.5, ge=0, lt=1)
    mode: str = param("a", choices=("a", "b"))


@dataclass
class Outer:
    count: int = param(3, ge=1)
    limit: float | None = param(None, gt=0)
    flag: bool = True
    inner: Inner = section(Inner)


@pytest.mark.parametrize(
    "rule,text",
    [
        (Rule(low=1), ">= 1"),
        (Rule(low=0, low_open=True), "> 0"),
        (Rule(low=0, high=1, high_open=True), "in [0, 1)"),
        (Rule(low=0.0, high=float("inf")), "in [0.0, inf]"),
        (Rule(high=5, high_open=True), "< 5"),
        (Rule(low=1, noun="an integer"), "an integer >= 1"),
    ],
)
def test_rule_text(rule, text):
    assert rule.describe() == text


@pytest.mark.parametrize(
    "updates,message",
    [
        ({"count": 0}, "x.count: must be >= 1, got 0"),
        ({"count": 1.5}, "x.count: must be int, got 1.5"),
        ({"count": True}, "x.count: must be int, got True"),
        ({"flag": 1}, "x.flag: must be true or false, got 1"),
        ({"limit": -1}, "x.limit: must be > 0 or null, got -1"),
        ({"limit": "soon"}, "x.limit: must be float or null, got 'soon'"),
        ({"inner": {"rate": 1.0}}, "x.inner.rate: must be in [0, 1), got 1.0"),
        ({"inner": {"mode": "c"}}, "x.inner.mode: 'c' not allowed (allowed: a, b)"),
        ({"inner": 3}, "x.inner: must be a mapping of rate, mode"),
        ({"other": 3}, "x.other: unknown field (allowed: count, limit, flag, inner)"),
    ],
)
def test_one_line_errors(updates, message):
    with pytest.raises(ConfigError) as err:
        build(Outer, updates, "x")
    assert str(err.value) == message


def test_build_coerces_and_copies():
    base = build(Outer, {"count": 2, "limit": 4, "inner": {"rate": 0}}, "x")
    assert base.limit == 4.0 and isinstance(base.limit, float) and isinstance(base.inner.rate, float)
    other = build(Outer, {"inner": {"mode": "b"}}, "x", base)
    assert other.inner.mode == "b" and base.inner.mode == "a" and other.count == 2


def test_validate_catches_values_set_in_code_and_check_value():
    obj = apply(Outer(), {}, "x")
    obj.inner.rate = 2.0
    with pytest.raises(ConfigError, match=r"^y.inner.rate: must be in \[0, 1\), got 2.0$"):
        validate(obj, "y")
    assert check_value(Outer, "count", 4, "count") == 4
    with pytest.raises(ConfigError, match="^count: must be >= 1, got 0$"):
        check_value(Outer, "count", 0, "count")


def test_variant_fields_are_set_only_by_the_registry():
    assert algorithm_config("iql_shared", {}).share_params is True
    assert algorithm_config("vdn", {}).mixer == "vdn"
    with pytest.raises(ConfigError, match=r"algo.share_params: fixed to True by 'iql_shared' \(for False choose algo=iql\)"):
        algorithm_config("iql_shared", {"share_params": False})
    with pytest.raises(ConfigError, match=r"algo.mixer: fixed to 'vdn' by 'vdn' \(for 'qmix' choose algo=qmix\)"):
        algorithm_config("vdn", {"mixer": "qmix"})
