"""Progress of an experiment's run: hooks called per agent and episode, shown as lines or live."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from xrl_core.agents.dqn import EpisodeStats


class Reporter:
    """Progress hooks of a run; this one does nothing (see `RichReporter`)."""

    def start_agent(self, index: int, episodes: int) -> None: ...
    def episode(self, index: int, stats: EpisodeStats) -> None: ...
    def phase(self, index: int, text: str) -> None: ...
    def finish_agent(self, index: int, skipped: bool = False) -> None: ...


class LineReporter(Reporter):
    """One printed line every `every` episodes per agent: for logs and worker processes."""

    def __init__(self, every: int = 10):
        self.every = every
        self.t0: dict[int, float] = {}

    def _say(self, text: str) -> None:
        print(time.strftime("%H:%M:%S"), text, flush=True)  # noqa: T201

    def start_agent(self, index: int, episodes: int) -> None:
        self.t0[index] = time.perf_counter()
        self._say(f"agent {index}: start, {episodes} episodes")

    def episode(self, index: int, stats: EpisodeStats) -> None:
        if stats.episode % self.every == 0:
            self._say(f"agent {index}: episode {stats.episode} R {stats.ret:.2f} "
                      f"len {stats.length} eps {stats.epsilon:.3f} "
                      f"Q0 {' '.join(f'{q:.3f}' for q in stats.q0)} "
                      f"{time.perf_counter() - self.t0.get(index, 0.0):.0f} s")

    def phase(self, index: int, text: str) -> None:
        if text:
            self._say(f"agent {index}: {text}")

    def finish_agent(self, index: int, skipped: bool = False) -> None:
        self._say(f"agent {index}: {'already done' if skipped else 'done'}")


class RichReporter(Reporter):
    """A rich progress bar per agent: episodes, reward, epsilon, steps/s."""

    def __init__(self, agents: int):
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.progress = Progress(
            TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("{task.fields[stats]}"), TextColumn("{task.fields[note]}"),
            TimeElapsedColumn(), TimeRemainingColumn())
        self.overall = self.progress.add_task("agents", total=agents, stats="", note="")
        self.tasks: dict[int, Any] = {}

    def __enter__(self) -> RichReporter:
        self.progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.stop()

    def start_agent(self, index: int, episodes: int) -> None:
        self.tasks[index] = self.progress.add_task(f"agent {index}", total=episodes, stats="",
                                                   note="warm-up")

    def episode(self, index: int, stats: EpisodeStats) -> None:
        text = (f"R {stats.ret:6.2f}  eps {stats.epsilon:.3f}  "
                f"{stats.steps_per_s:4.0f} steps/s")
        self.progress.update(self.tasks[index], advance=1, stats=text, note="")

    def phase(self, index: int, text: str) -> None:
        if index in self.tasks:
            self.progress.update(self.tasks[index], note=text)

    def finish_agent(self, index: int, skipped: bool = False) -> None:
        if index in self.tasks:
            self.progress.update(self.tasks[index], note="done", visible=not skipped)
        self.progress.advance(self.overall)
