"""Who sees what: between subjects by block randomisation, within subjects in the orders of a
balanced Latin square (Williams, 1949), each assigned by the participant's slot.

Both are pure functions of (conditions, seed, slot), so an assignment can be recomputed and
checked. Slots are taken lowest-free-first: with n participants in slots 0..n-1, every
complete block holds each condition (between) or each order (within) exactly once.
"""

from __future__ import annotations

import random
from collections.abc import Sequence


def balanced_latin_square(n: int) -> list[list[int]]:
    """Orders of 0..n-1 in which each condition comes at each position, and each one follows
    each other one, equally often: n rows for an even n, 2n (the square and its mirror) for an
    odd n, where n rows cannot balance the carry-over."""
    if n < 1:
        raise ValueError("a Latin square needs one condition or more")
    first = [0]
    for k in range(1, n):  # 0, 1, n-1, 2, n-2, ...
        first.append((k + 1) // 2 if k % 2 else n - k // 2)
    rows = [[(c + r) % n for c in first] for r in range(n)]
    if n % 2:
        rows += [row[::-1] for row in rows]
    return rows


def block(size: int, seed: int, index: int) -> list[int]:
    """The `index`-th block: 0..size-1 in a random order, drawn from (seed, index) alone."""
    order = list(range(size))
    random.Random(f"{seed}:{index}").shuffle(order)
    return order


def sequence(design: str, conditions: Sequence[str], seed: int, slot: int) -> list[str]:
    """The conditions the participant in `slot` meets, in order (between: one; random and fixed
    designs draw per trial: all of them, as listed)."""
    k = len(conditions)
    if design == "between":
        return [conditions[block(k, seed, slot // k)[slot % k]]]
    if design == "within":
        rows = balanced_latin_square(k)
        row = rows[block(len(rows), seed, slot // len(rows))[slot % len(rows)]]
        return [conditions[i] for i in row]
    return list(conditions)


def orders(design: str, conditions: Sequence[str]) -> list[list[str]]:
    """Every sequence the design assigns, each equally often over a complete block."""
    if design == "between":
        return [[c] for c in conditions]
    if design == "within":
        return [[conditions[i] for i in row] for row in balanced_latin_square(len(conditions))]
    return [list(conditions)]
