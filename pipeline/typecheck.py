"""Checking a value read from YAML against a dataclass field's type hint (stages.yaml params,
policy configs): the one place that says what ``int``, ``list[int]`` or a ``Literal`` accept.

Value constraints are declared on the field with ``Annotated``, so a new param gets its
check by declaration: ``steps: Annotated[int, AtLeast(1)]``, ``seeds: Seeds`` (non-empty,
distinct, non-negative), ``device: Device``.
"""

from __future__ import annotations

import operator
import re
import types
import typing
from dataclasses import dataclass
from typing import Annotated, Any

COMPARISONS = {">=": operator.ge, ">": operator.gt, "<=": operator.le}


@dataclass(frozen=True)
class Bound:
    """A numeric bound a value must keep (``op`` one of ``COMPARISONS``)."""

    op: str
    bound: float

    def holds(self, value) -> bool:
        return COMPARISONS[self.op](value, self.bound)

    def __str__(self) -> str:
        return f"{self.op} {self.bound:g}"


def AtLeast(bound: float) -> Bound:  # a function, named as the constraint it declares
    return Bound(">=", bound)


def Above(bound: float) -> Bound:
    return Bound(">", bound)


def AtMost(bound: float) -> Bound:
    return Bound("<=", bound)


@dataclass(frozen=True)
class NonEmpty:
    def holds(self, value) -> bool:
        return len(value) > 0

    def __str__(self) -> str:
        return "non-empty"


@dataclass(frozen=True)
class Distinct:
    def holds(self, value) -> bool:
        return len(set(map(repr, value))) == len(value)

    def __str__(self) -> str:
        return "without repeats"


@dataclass(frozen=True)
class Matches:
    pattern: str

    def holds(self, value) -> bool:
        return re.fullmatch(self.pattern, value) is not None

    def __str__(self) -> str:
        return f"matching {self.pattern}"


Positive = Annotated[int, AtLeast(1)]
Count = Annotated[int, AtLeast(0)]
Seeds = Annotated[list[Count], NonEmpty(), Distinct()]
Device = Annotated[str, Matches(r"auto|cpu|mps|cuda(:\d+)?")]


def matches(value: Any, expected: Any) -> bool:
    origin = typing.get_origin(expected)
    args = typing.get_args(expected)
    if expected is Any:
        return True
    if origin is Annotated:
        return matches(value, args[0]) and all(c.holds(value) for c in args[1:])
    if origin in (typing.Union, types.UnionType):
        return any(matches(value, arg) for arg in args)
    if expected is type(None):
        return value is None
    if origin in (list, tuple):
        if not isinstance(value, list | tuple):
            return False
        item_type = args[0] if args else Any
        return all(matches(item, item_type) for item in value)
    if origin is dict:
        return isinstance(value, dict) and all(matches(v, args[1]) for v in value.values())
    if origin is typing.Literal:
        return value in args
    if expected is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    if expected is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if not isinstance(expected, type):
        return True  # a hint we cannot check (a type variable, a string): the class checks
    return isinstance(value, expected)


def type_name(expected: Any) -> str:
    origin, args = typing.get_origin(expected), typing.get_args(expected)
    if origin is typing.Literal:
        return "one of " + ", ".join(map(repr, args))
    if origin is Annotated:
        return f"{type_name(args[0])} ({', '.join(map(str, args[1:]))})"
    if origin in (list, tuple) and args:
        return f"a list of {type_name(args[0])}"
    return getattr(expected, "__name__", None) or str(expected).replace("typing.", "")


def check_fields(values: dict[str, Any], cls: type, allowed: set[str], what: str) -> None:
    """Raise ``FieldError`` for the first key of ``values`` not in ``allowed`` or whose value
    does not match ``cls``'s type hint."""
    hints = typing.get_type_hints(cls, include_extras=True)
    for key, value in values.items():
        if key not in allowed:
            raise FieldError(key, f"unknown key of {what}; known: {sorted(allowed)}")
        if not matches(value, hints[key]):
            raise FieldError(
                key, f"expected {type_name(hints[key])}, got {value!r} ({type(value).__name__})"
            )


class FieldError(ValueError):
    """A bad field value; ``key`` names the field (a dotted path below the checked mapping)."""

    def __init__(self, key: str, message: str):
        super().__init__(f"{key}: {message}")
        self.key, self.message = key, message
