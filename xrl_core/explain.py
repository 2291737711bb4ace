"""Turning numbers into English: explanations and counterfactuals (Cruz et al., 2021, 5.4).

Pure functions, no web. Every sentence is built from an agent's own words (a goal phrase such
as "reaching the table" and one phrase per action such as "move to the right"), so no task
word is hard-coded here. Two styles:

- "probability": "I chose to move to the right because it has a 95.8% probability of
  reaching the table." (the paper's proposal), hedged when the evidence is thin;
- "q_value": "I chose to move to the right because it has a Q-value of 0.744." (the paper's
  baseline, kept word for word for user studies that compare the two, never hedged).

Longer than the other modules (about 470 lines): the same sentences are written two ways,
`explain_rows` (one string per state) and `sentence_pieces` (byte pieces for the batch
encoder), and keeping them side by side is what keeps them the same (tests compare them).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

Style = Literal["probability", "q_value"]

_VOWELS = set("aeiou")
_IRREGULAR_GERUNDS = {"be": "being", "see": "seeing", "flee": "fleeing", "lie": "lying",
                      "die": "dying", "tie": "tying", "go": "going", "do": "doing"}


def gerund(phrase: str) -> str:
    """"move to the right" -> "moving to the right": the -ing form of the phrase's first verb.

    English spelling rules cover the usual robot verbs (move, stay, grab, put, place, rotate,
    wait, open); agents whose verbs defeat them give the gerund phrase explicitly.
    """
    head, _, rest = phrase.strip().partition(" ")
    verb = head.lower()
    if verb in _IRREGULAR_GERUNDS:
        ing = _IRREGULAR_GERUNDS[verb]
    elif verb.endswith("ie"):
        ing = verb[:-2] + "ying"
    elif verb.endswith(("ee", "ye", "oe")):
        ing = verb + "ing"
    elif verb.endswith("e") and len(verb) > 2:
        ing = verb[:-1] + "ing"
    elif _doubles_final_consonant(verb):
        ing = verb + verb[-1] + "ing"
    else:
        ing = verb + "ing"
    if head[:1].isupper():
        ing = ing[:1].upper() + ing[1:]
    return f"{ing} {rest}" if rest else ing


def _doubles_final_consonant(verb: str) -> bool:
    """One-syllable consonant-vowel-consonant verbs double the consonant: grab, stop, put."""
    if len(verb) < 3 or not verb.isalpha():
        return False
    c1, v, c2 = verb[-3], verb[-2], verb[-1]
    vowel_groups = sum(1 for i, ch in enumerate(verb)
                       if ch in _VOWELS and (i == 0 or verb[i - 1] not in _VOWELS))
    return (c1 not in _VOWELS and v in _VOWELS and c2 not in _VOWELS
            and c2 not in "wxy" and vowel_groups == 1)


def format_percent(p: float) -> str:
    """0.958 -> "95.8%", 1.0 -> "100%"; never rounds an uncertain value to 100% or 0%.

    Values outside [0, 1] (no estimator gives them) are clipped to it.
    """
    p = min(max(float(p), 0.0), 1.0)
    v = p * 100.0
    s = f"{v:.1f}"
    if s == "100.0" and p < 1.0:
        s = "99.9"
    elif s == "0.0" and p > 0.0:
        s = "0.1"
    if s.endswith(".0"):
        s = s[:-2]
    return s + "%"


def format_q(q: float) -> str:
    """A Q-value as the paper writes it: 0.744, 1, -0.181 (three decimals at most)."""
    s = f"{float(q):.3f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def article(number: str) -> str:
    """ "a" or "an" before a spoken number: an 80%, an 8.5%, an 11%, an 18%, a 95.8%."""
    whole = number.split(".")[0].rstrip("%").lstrip("-")
    if whole.startswith("8") or whole in ("11", "18"):
        return "an"
    return "a"


@dataclass(frozen=True)
class Templates:
    """An agent's sentence templates, derived from its goal phrase and action phrases."""

    goal: str
    """What success means, as a gerund phrase: "reaching the table"."""
    phrases: tuple[str, ...]
    """One infinitive phrase per action: "move to the right"."""
    gerunds: tuple[str, ...]
    """The same phrases as gerunds: "moving to the right"."""

    @classmethod
    def from_phrases(cls, goal: str, phrases: Sequence[str],
                     gerunds: Sequence[str | None] | None = None) -> Templates:
        given = list(gerunds) if gerunds is not None else [None] * len(phrases)
        if len(given) != len(phrases):
            raise ValueError("give one gerund per action phrase (or None to derive it)")
        ger = tuple(g.strip() if g else gerund(p) for p, g in zip(phrases, given, strict=True))
        return cls(goal.strip(), tuple(p.strip() for p in phrases), ger)

    def _hedge(self, evidence: int | None, place: str) -> str:
        if evidence is None:
            return ""
        if evidence == 0:
            return f"I have never tried it {place}, so this is only a guess"
        times = "only once" if evidence == 1 else f"only {evidence} times"
        return f"I have tried it {times} {place}, so I am not sure yet"

    def chosen(self, a: int, value: float, style: Style = "probability",
               thin_evidence: int | None = None, place: str = "from here",
               best: tuple[int, float] | None = None) -> str:
        """Why action `a` was chosen; `thin_evidence` (a count) hedges the sentence.

        `best` is the compared alternative with the highest value (its index and value): a
        chosen action below it, or at 0%, is worded with "although", not "because".
        """
        fmt = format_q if style == "q_value" else format_percent
        c = fmt(value)
        b_text = fmt(best[1]) if best is not None else None
        better = best is not None and b_text != c and best[1] > value
        if not better and (style == "q_value" or c != "0%"):
            if style == "q_value":
                return f"I chose to {self.phrases[a]} because it has a Q-value of {c}."
            sentence = f"I chose to {self.phrases[a]} because it has {article(c)} {c} " \
                       f"probability of {self.goal}"
            if thin_evidence is not None:
                sentence += ", though " + self._hedge(thin_evidence, place)
            return sentence + "."
        if style == "q_value":
            sentence = f"I chose to {self.phrases[a]}, although it has a Q-value of only {c}"
        else:
            sentence = (f"I chose to {self.phrases[a]}, although it has only {article(c)} {c} "
                        f"probability of {self.goal}")
            if thin_evidence is not None:
                sentence += " (" + self._hedge(thin_evidence, place) + ")"
        if better and best is not None:
            sentence += f"; {self.gerunds[best[0]]} has {b_text}"
        return sentence + "."

    def ended(self, kind: int, place: str = "from here") -> str:
        """A terminal state (`kind` 1: the goal, 2: a failure, 3: unknown), where no action
        changes anything."""
        return f"Nothing I do {place} changes anything: the task is over{self._ending(kind)}."

    def _ending(self, kind: int) -> str:
        return {1: f", and it ended in {self.goal}",
                2: f", and it ended without {self.goal}"}.get(kind, "")

    def unchanged(self, other: int) -> str:
        """The counterfactual of a terminal state: the other action changes nothing either."""
        return f"{_capital(self.gerunds[other])} would not change anything either."

    def counterfactual(self, other: int, other_value: float, chosen: int, chosen_value: float,
                       style: Style = "probability", thin_evidence: int | None = None,
                       place: str = "from here") -> str:
        """Why action `other` was not chosen, compared to the chosen one."""
        fmt = format_q if style == "q_value" else format_percent
        o, c = fmt(other_value), fmt(chosen_value)
        phrase, ger = self.phrases[other], self.gerunds[chosen]
        # Equal as printed but not equal: "about the same", and which way the difference goes.
        near = ("" if other_value == chosen_value else
                ", though slightly lower" if other_value < chosen_value
                else ", even slightly higher")
        same = "the same" if not near else "about the same"
        if style == "q_value":
            if o == c:
                return (f"I did not choose to {phrase}: it has {same} Q-value of {o} as "
                        f"{ger}{near}.")
            if other_value < chosen_value:
                return (f"I did not choose to {phrase} because it has a Q-value of only {o}, "
                        f"compared to {c} for {ger}.")
            return (f"I did not choose to {phrase} even though it has a Q-value of {o}, "
                    f"compared to {c} for {ger}.")
        if o == c:
            sentence = (f"I did not choose to {phrase}: it has {same} {o} probability of "
                        f"{self.goal} as {ger}{near}")
        elif other_value < chosen_value:
            sentence = (f"I did not choose to {phrase} because it has only {article(o)} {o} "
                        f"probability of {self.goal}, compared to {c} for {ger}")
        else:
            sentence = (f"I did not choose to {phrase} even though it has {article(o)} {o} "
                        f"probability of {self.goal}, compared to {c} for {ger}")
        if thin_evidence is not None:
            sentence += " (" + self._hedge(thin_evidence, place) + ")"
        return sentence + "."


def _capital(text: str) -> str:
    return text[:1].upper() + text[1:]


_PERCENTS = np.array([f"{k / 10:.1f}".removesuffix(".0") + "%" for k in range(1001)],
                     dtype=object)
"""format_percent's every possible output, indexed by the per-mille code."""
_ART_PERCENTS = np.array([f"{article(x)} {x}" for x in _PERCENTS], dtype=object)
_CODE_OF = {x: k for k, x in enumerate(_PERCENTS.tolist())}
_PERCENTS_B = np.array([x.encode() for x in _PERCENTS.tolist()] + [b""], dtype=object)[:-1]
_ART_PERCENTS_B = np.array([x.encode() for x in _ART_PERCENTS.tolist()] + [b""],
                           dtype=object)[:-1]


def percent_codes(p: NDArray[np.float64]) -> NDArray[np.int64]:
    """Per-mille codes k with format_percent(p) == _PERCENTS[k], for a whole array at once."""
    p = np.asarray(p, dtype=np.float64)
    scaled = p * 1000.0
    k = np.rint(scaled).astype(np.int64)
    near_tie = np.abs(scaled - np.floor(scaled) - 0.5) < 1e-6
    if near_tie.any():  # where binary rounding could differ from format_percent's, ask it
        for idx in zip(*np.nonzero(near_tie), strict=True):
            k[idx] = _CODE_OF[format_percent(float(p[idx]))]
    k = np.where((k >= 1000) & (p < 1.0), 999, k)
    k = np.where((k <= 0) & (p > 0.0), 1, k)
    return np.clip(k, 0, 1000)


def _q_codes(q: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.object_]]:
    """Codes into a table of format_q strings; equal strings share a code."""
    uniq, inverse = np.unique(q, return_inverse=True)
    strings = [format_q(x) for x in uniq.tolist()]
    table = list(dict.fromkeys(strings))
    code_of = {x: i for i, x in enumerate(table)}
    per_uniq = np.array([code_of[x] for x in strings], dtype=np.int64)
    return per_uniq[inverse.reshape(q.shape)], np.array(table, dtype=object)


def _obj(items: Sequence[str]) -> NDArray[np.object_]:
    out = np.empty(len(items), dtype=object)
    out[:] = list(items)
    return out


def sentence_pieces(
    templates: Templates,
    chosen: NDArray[np.int64],
    compared: Sequence[int],
    values: NDArray[np.float64],
    style: Style = "probability",
    evidence: NDArray[np.int64] | None = None,
    min_evidence: int = 10,
    places: NDArray[np.object_] | None = None,
    as_bytes: bool = False,
    ends: NDArray[np.int64] | None = None,
) -> tuple[NDArray[np.object_], NDArray[np.object_]]:
    """The sentences of a batch as pieces to join: (N, 5) explanations, (N, K-1, 7) counterfactuals.

    The same words as `Templates.chosen` and `Templates.counterfactual`, built with array
    lookups over the whole batch instead of one call per sentence.
    `places` (N,) holds "from room 0"-style strings for the hedges ("from here" if None).
    With `as_bytes` every piece (and `places`) is UTF-8 bytes instead of str. `ends` (N,)
    marks terminal states as `Templates.ended` numbers them (0: not terminal).
    """
    def w(x: str) -> Any:
        return x.encode() if as_bytes else x

    def table(items: Sequence[str]) -> NDArray[np.object_]:
        return _obj([w(x) for x in items])

    empty = w("")
    chosen = np.asarray(chosen, dtype=np.int64)
    values = np.asarray(values, dtype=np.float64)
    n, k = values.shape
    comp = np.asarray(list(compared), dtype=np.int64)
    col = np.full(max(int(comp.max()), int(chosen.max(initial=0))) + 1, -1, dtype=np.int64)
    col[comp] = np.arange(k)
    jc = col[chosen]
    rows = np.arange(n)
    phr, ger = templates.phrases, templates.gerunds
    goal = templates.goal
    q_style = style == "q_value"
    percents = _PERCENTS_B if as_bytes else _PERCENTS
    art_percents = _ART_PERCENTS_B if as_bytes else _ART_PERCENTS
    if q_style:
        codes, q_table = _q_codes(values)
        num_o = (table(q_table.tolist()) if as_bytes else q_table)[codes]
    else:
        codes = percent_codes(values)
        num_o = percents[codes]
    num_c = num_o[rows, jc]
    code_c = codes[rows, jc]
    thin = np.full((n, k), -1, dtype=np.int64)
    if evidence is not None and not q_style:
        ev = np.asarray(evidence, dtype=np.int64)
        thin = np.where(ev < min_evidence, ev, -1)

    place_of = (np.full(n, w("from here"), dtype=object) if places is None
                else np.asarray(places, dtype=object))

    def hedges(counts: NDArray[np.int64], mask: NDArray[np.bool_], before: str,
               after: str) -> NDArray[np.object_]:
        """Templates._hedge's words where `mask`, built with array lookups."""
        out = np.full(mask.shape, empty, dtype=object)
        idx = np.nonzero(mask)
        c = counts[idx]
        kind = np.minimum(c, 2)
        uniq, inv = np.unique(c, return_inverse=True)
        numbers = table([str(x) for x in uniq.tolist()])[inv.reshape(-1)]
        h1 = table(["I have never tried it ", "I have tried it only once ",
                    "I have tried it only "])[kind]
        h2 = np.where(kind == 2, numbers + w(" times "), empty)
        h3 = table([", so this is only a guess", ", so I am not sure yet",
                    ", so I am not sure yet"])[kind]
        out[idx] = w(before) + h1 + h2 + place_of[idx[0]] + h3 + w(after)
        return out

    others = np.arange(k)[None, :] != jc[:, None]
    # The best compared alternative of each row (the first of equals), for "although".
    masked = np.where(others, values, -np.inf)
    jb = np.argmax(masked, axis=1)
    has_other = others.any(axis=1)
    better = has_other & (masked[rows, jb] > values[rows, jc]) & (codes[rows, jb] != code_c)
    although = better if q_style else better | (code_c == 0)
    expl = np.empty((n, 5), dtype=object)
    best_tail = np.where(better, table([f"; {g} has " for g in ger])[comp[jb]] + num_o[rows, jb],
                         empty)
    if q_style:
        expl[:, 0] = np.where(
            although, table([f"I chose to {x}, although it has a Q-value of only " for x in phr])[
                chosen],
            table([f"I chose to {x} because it has a Q-value of " for x in phr])[chosen])
        expl[:, 1] = num_c
        expl[:, 2] = empty
        expl[:, 3] = empty
    else:
        expl[:, 0] = np.where(
            although, table([f"I chose to {x}, although it has only " for x in phr])[chosen],
            table([f"I chose to {x} because it has " for x in phr])[chosen])
        expl[:, 1] = art_percents[code_c]
        expl[:, 2] = w(f" probability of {goal}")
        thin_c = thin[rows, jc]
        hedged = thin_c >= 0
        if hedged.any():
            expl[:, 3] = np.where(although, hedges(thin_c, hedged & although, " (", ")"),
                                  hedges(thin_c, hedged & ~although, ", though ", ""))
        else:
            expl[:, 3] = empty
    expl[:, 4] = best_tail + w(".")

    same = codes == code_c[:, None]
    exact = values == values[rows, jc][:, None]
    lower = values < values[rows, jc][:, None]
    variant = np.where(same, np.where(exact, 2, np.where(lower, 3, 4)), np.where(lower, 0, 1))
    if q_style:
        heads = [[f"I did not choose to {x} because it has a Q-value of only " for x in phr],
                 [f"I did not choose to {x} even though it has a Q-value of " for x in phr],
                 [f"I did not choose to {x}: it has the same Q-value of " for x in phr],
                 [f"I did not choose to {x}: it has about the same Q-value of " for x in phr]]
        mids = table([", compared to ", ", compared to ", " as ", " as ", " as "])
        first = num_o
    else:
        heads = [[f"I did not choose to {x} because it has only " for x in phr],
                 [f"I did not choose to {x} even though it has " for x in phr],
                 [f"I did not choose to {x}: it has the same " for x in phr],
                 [f"I did not choose to {x}: it has about the same " for x in phr]]
        mids = table([f" probability of {goal}, compared to "] * 2
                     + [f" probability of {goal} as "] * 3)
        first = np.where(same, num_o, art_percents[codes])
    heads.append(heads[3])
    head_table = np.array([table(h) for h in heads], dtype=object)
    near = table(["", "", "", ", though slightly lower", ", even slightly higher"])[variant]
    cf = np.empty((n, k, 7), dtype=object)
    cf[:, :, 0] = head_table[variant, comp[None, :]]
    cf[:, :, 1] = first
    cf[:, :, 2] = mids[variant]
    cf[:, :, 3] = np.where(same, empty, num_c[:, None])
    cf[:, :, 4] = np.where(same, table(ger)[chosen][:, None] + near,
                           table([f" for {g}" for g in ger])[chosen][:, None])
    other_thin = (thin >= 0) & others
    cf[:, :, 5] = hedges(thin, other_thin, " (", ")") if other_thin.any() else empty
    cf[:, :, 6] = w(".")
    if ends is not None:
        ended = np.asarray(ends, dtype=np.int64) > 0
        if ended.any():
            kinds = np.asarray(ends, dtype=np.int64)[ended]
            expl[ended, 0] = w("Nothing I do ")
            expl[ended, 1] = place_of[ended]
            expl[ended, 2] = table([" changes anything: the task is over" + templates._ending(x)
                                    for x in range(4)])[np.minimum(kinds, 3)]
            expl[ended, 3] = empty
            expl[ended, 4] = w(".")
            unchanged = table([_capital(g) for g in ger])[comp]
            cf[ended, :, 0] = unchanged[None, :]
            cf[ended, :, 1:6] = empty
            cf[ended, :, 2] = w(" would not change anything either")
    return expl, cf[others].reshape(n, k - 1, 7)


def explain_rows(
    templates: Templates,
    chosen: NDArray[np.int64],
    compared: Sequence[int],
    values: NDArray[np.float64],
    style: Style = "probability",
    evidence: NDArray[np.int64] | None = None,
    min_evidence: int = 10,
    places: Sequence[str] | None = None,
    place_index: NDArray[np.int64] | None = None,
    ends: NDArray[np.int64] | None = None,
) -> tuple[list[str], list[list[str]]]:
    """Sentences for a batch: one explanation and len(compared) - 1 counterfactuals per row.

    `chosen` (N,) holds action indices (each one of `compared`), `values` (N, K) the number
    each sentence quotes (P or Q) for the compared actions, `evidence` (N, K) how many times
    each pair was tried (a count under `min_evidence` hedges the sentence); row i's place is
    `places[place_index[i]]` ("from here" without places); `ends` (N,) marks terminal states
    (`Templates.ended`'s kinds, 0 for the others).
    """
    n = len(np.asarray(chosen))
    where = (np.zeros(n, dtype=np.int64) if place_index is None
             else np.asarray(place_index, dtype=np.int64))
    if n <= 4:  # a few rows: the scalar templates are quicker than setting up arrays
        return _explain_few(templates, chosen, compared, values, style, evidence, min_evidence,
                            places, where, ends)
    place_strings = None
    if places is not None:
        uniq, inverse = np.unique(where, return_inverse=True)
        place_strings = _obj(["from " + places[int(i)] for i in uniq.tolist()])[
            inverse.reshape(-1)]
    expl, cf = sentence_pieces(templates, chosen, compared, values, style, evidence,
                               min_evidence, place_strings, ends=ends)
    explanations = ["".join(r) for r in expl.tolist()]
    counterfactuals = [["".join(c) for c in row] for row in cf.tolist()]
    return explanations, counterfactuals


def best_other(compared: Sequence[int], values: Sequence[float],
               chosen: int) -> tuple[int, float] | None:
    """The compared action other than `chosen` with the highest value (the first of equals)."""
    best: tuple[int, float] | None = None
    for b, v in zip(compared, values, strict=True):
        if b != chosen and (best is None or v > best[1]):
            best = (b, v)
    return best


def _explain_few(templates: Templates, chosen: NDArray[np.int64], compared: Sequence[int],
                 values: NDArray[np.float64], style: Style, evidence: NDArray[np.int64] | None,
                 min_evidence: int, places: Sequence[str] | None,
                 where: NDArray[np.int64],
                 ends: NDArray[np.int64] | None) -> tuple[list[str], list[list[str]]]:
    col_of = {a: j for j, a in enumerate(compared)}
    explanations, counterfactuals = [], []
    for i, a in enumerate(np.asarray(chosen).tolist()):
        j = col_of[a]
        vals = np.asarray(values[i], dtype=np.float64).tolist()
        place = "from " + places[int(where[i])] if places is not None else "from here"
        end = int(ends[i]) if ends is not None else 0
        if end:
            explanations.append(templates.ended(end, place))
            counterfactuals.append([templates.unchanged(b) for b in compared if b != a])
            continue
        thin: list[int | None] = [None] * len(vals)
        if evidence is not None and style != "q_value":
            thin = [None if e >= min_evidence else int(e) for e in np.asarray(evidence[i]).tolist()]
        explanations.append(templates.chosen(a, vals[j], style, thin[j], place,
                                             best_other(compared, vals, a)))
        counterfactuals.append([
            templates.counterfactual(b, vals[jb], a, vals[j], style, thin[jb], place)
            for jb, b in enumerate(compared) if b != a])
    return explanations, counterfactuals
