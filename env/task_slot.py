"""The task an env plays, as both envs hold it (and LeRobot's ``lerobot-eval`` reads it)."""

from __future__ import annotations

from typing import Any


class TaskSlot:
    """Mixin for an env with a ``task`` (a dataclass with ``describe()``).

    A task given (at construction, in reset options or by ``set_attr("task", ...)``) stays
    for every later reset; an env never given one (a bare ``gym.make``, as lerobot-eval makes
    it) draws a task from each reset's seed and plays it with ``play_drawn``.
    """

    _task: Any = None
    _task_given: bool = False

    @property
    def task(self) -> Any:
        return self._task

    @task.setter
    def task(self, task: Any) -> None:
        self._task, self._task_given = task, task is not None

    @property
    def task_given(self) -> bool:
        return self._task_given

    def play_drawn(self, task: Any) -> None:
        """Play ``task`` this episode without making it given (the next reset draws again)."""
        self._task = task

    @property
    def task_description(self) -> str:
        """The task in words (lerobot-eval reads it into ``observation['task']``)."""
        return self._task.describe() if self._task is not None else ""
