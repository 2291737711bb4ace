"""/explain questions about a Q-network that wait together, answered with one forward pass.

A worker reads /explain requests on its event loop and computes the answers in its thread
pool. While it computes, the requests of other clients wait in their sockets or in their
turn; each reaches
`NetworkBatcher.answer` two turns of the loop after its socket was read. The first question
to arrive starts the count of turns: the flush waits until QUIET_TURNS turns in a row brought
no new question (or `max_batch` are waiting), so that all the requests already read get in,
then answers the questions that ask the same of the same loaded version in one call to
`answer.answer`. A turn of an otherwise idle loop is little more than a poll of the
sockets: a lone question waits a few tens of microseconds, never for more questions to come.

Most of what a camera image costs is per call rather than per image (torch's per-layer calls,
the sentences, numpy's set-up), so the images waiting together share one call
(docs/benchmarks.md has the figures). A batched answer equals the one the image gets
alone up to float32 rounding: the network's arithmetic is not bit-for-bit the same at every
batch size.
"""

from __future__ import annotations

import asyncio
import dataclasses
import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from service.explain import answers
from service.explain.answer import Answer, answer
from service.explain.loaded import AgentDef, LoadedVersion
from service.explain.questions import Asked
from service.runtime.observability import NETWORK_BATCH
from xrl_core.explain import Style

QUIET_TURNS = 2
"""Turns of the event loop without a new question before those waiting are answered."""


@dataclass
class _Group:
    """Questions waiting that can share a call: same loaded version, same options."""

    definition: AgentDef
    version: LoadedVersion
    waiting: list[tuple[Asked, asyncio.Future[Answer]]] = field(default_factory=list)


class NetworkBatcher:
    """Answers a worker's /explain questions about Q-networks, those waiting together at once.

    Lives on one event loop (one per worker) and is only touched from it; on another loop (a
    test client's next portal, say) it starts afresh, since the old loop's turns are over.
    """

    def __init__(self, max_batch: int, quiet_turns: int = QUIET_TURNS):
        """`max_batch` (XRL_NETWORK_BATCH_SIZE): questions answered by one call at most; this
        many waiting are answered at once."""
        self.max_batch = max_batch
        self.quiet_turns = quiet_turns
        self._groups: dict[tuple[Any, ...], _Group] = {}
        self._waiting = 0
        self._arrived = False  # a question came since the last turn
        self._quiet = 0  # turns in a row without one
        self._ticking = False
        self._loop: asyncio.AbstractEventLoop | None = None

    async def answer(self, d: AgentDef, lv: LoadedVersion,
                     asked: Asked, style: Style) -> bytes:
        """The /explain body of `asked` (one checked state) in `style`, without calibration."""
        return answers.body(await self.explain(d, lv, dataclasses.replace(asked, style=style)),
                            batch=False)

    async def explain(self, d: AgentDef, lv: LoadedVersion, asked: Asked) -> Answer:
        """The answer to `asked` (one checked state), as `answer.answer` makes it: at once
        where the version's model gains nothing from company (a table), else with the
        questions waiting together."""
        if not lv.shares_passes:
            return answer(d, lv, asked)
        loop = asyncio.get_running_loop()
        if loop is not self._loop:
            self._loop, self._groups, self._waiting, self._ticking = loop, {}, 0, False
        future: asyncio.Future[Answer] = loop.create_future()
        key = (lv.token, asked.lead, tuple(asked.methods), tuple(asked.compared), asked.style,
               asked.chosen is None)
        group = self._groups.get(key)
        if group is None:
            group = self._groups[key] = _Group(d, lv)
        group.waiting.append((asked, future))
        self._waiting += 1
        self._arrived = True
        if self._waiting >= self.max_batch:
            self._flush()
        elif not self._ticking:
            self._ticking = True
            self._quiet = 0
            loop.call_soon(self._tick)
        return await future

    def _tick(self) -> None:
        """Once a turn of the loop while questions wait: answer them when it has gone quiet."""
        if not self._waiting:  # answered already (max_batch reached)
            self._ticking = False
            return
        self._quiet = 0 if self._arrived else self._quiet + 1
        self._arrived = False
        if self._quiet < self.quiet_turns:
            asyncio.get_running_loop().call_soon(self._tick)
            return
        self._ticking = False
        self._flush()

    def _flush(self) -> None:
        groups, self._groups, self._waiting = self._groups, {}, 0
        loop = asyncio.get_running_loop()
        for group in groups.values():
            for i in range(0, len(group.waiting), self.max_batch):
                waiting = [(a, f) for a, f in group.waiting[i:i + self.max_batch]
                           if not f.done()]  # not the cancelled
                if waiting:
                    # In the thread pool: the loop goes on reading other requests (/healthz,
                    # the tables' questions) while the model computes (ONNX Runtime lets go
                    # of the GIL), however long the pass takes.
                    done = loop.run_in_executor(None, _answer, group, [a for a, _ in waiting])
                    done.add_done_callback(functools.partial(_settle, waiting))


def _answer(group: _Group, asked: list[Asked]) -> list[Answer | Exception]:
    """The answers of the questions `asked` together, or for each the error it alone makes."""
    first = asked[0]
    together = dataclasses.replace(
        first, chosen=None if first.chosen is None else np.concatenate(
            [a.chosen for a in asked if a.chosen is not None]),
        x=np.concatenate([a.x for a in asked]))
    try:
        made = answer(group.definition, group.version, together)
    except Exception as e:  # noqa: BLE001 - it goes to the request(s) it belongs to
        if len(asked) == 1:
            return [e]
        # One image is at fault (non-finite Q-values, say): each alone, so only it fails.
        return [_answer(group, [one])[0] for one in asked]
    NETWORK_BATCH.observe(len(asked))
    return [made.row(i) for i in range(len(asked))]


def _settle(waiting: list[tuple[Asked, asyncio.Future[Answer]]],
            done: asyncio.Future[list[Answer | Exception]]) -> None:
    """On the loop: each question's future given its answer or its error."""
    try:
        results = done.result()
    except BaseException as e:  # noqa: BLE001 - the executor itself failed (shut down)
        results = [e if isinstance(e, Exception) else RuntimeError(str(e))] * len(waiting)
    for (_, future), result in zip(waiting, results, strict=True):
        if future.done():
            continue
        if isinstance(result, Exception):
            future.set_exception(result)
        else:
            future.set_result(result)
