"""Turning numbers into English: explanations and counterfactuals (Cruz et al., 2021, 5.4).

Pure functions, no web. Every sentence is built from an agent's own words (a goal phrase such
as "reaching the table" and one phrase per action such as "move to the right"), so no task
word is hard-coded here. Two styles:

- "probability": "I chose to move to the right because it has a 95.8% probability of
  reaching the table." (the paper's proposal), hedged when the evidence is thin;
- "q_value": "I chose to move to the right because it has a Q-value of 0.744." (the paper's
  baseline, kept word for word for user studies that compare the two, never hedged).

The words are written once, as templates (`English`: one per sentence kind); a few rows are
filled one at a time (`Templates`), a batch all at once (`sentence_pieces`), from the same
templates; tests compare the two.
"""

from __future__ import annotations

import functools
import string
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


class English:
    """Every word the explanations say, one template per sentence kind.

    The renderer fills the {slots}; it is the only code that makes words. A row at a time
    (`Templates`, a few states) and a batch at a time (`sentence_pieces`) fill these same
    templates (a second language is a second class with the same attributes).
    """

    chosen = "I chose to {action} because it has {a_number} probability of {goal}{though}{end}"
    chosen_below = ("I chose to {action}, although it has only {a_number} probability of "
                    "{goal}{aside}{better}{end}")
    q_chosen = "I chose to {action} because it has a Q-value of {number}{end}"
    q_chosen_below = "I chose to {action}, although it has a Q-value of only {number}{better}{end}"
    better = "; {other} has {number}"
    """The best alternative, where it beats the chosen action."""
    though = ", though {hedge}"
    aside = " ({hedge})"
    never_tried = "I have never tried it {place}, so this is only a guess"
    tried_once = "I have tried it only once {place}, so I am not sure yet"
    tried_times = "I have tried it only {count} times {place}, so I am not sure yet"
    ended = "Nothing I do {place} changes anything: the task is over{ending}{end}"
    ended_in = ", and it ended in {goal}"
    ended_without = ", and it ended without {goal}"
    unchanged = "{Other} would not change anything either."
    lower = ("I did not choose to {action} because it has only {a_number} probability of "
             "{goal}, compared to {chosen_number} for {chosen}{aside}.")
    higher = ("I did not choose to {action} even though it has {a_number} probability of "
              "{goal}, compared to {chosen_number} for {chosen}{aside}.")
    same = ("I did not choose to {action}: it has the same {number} probability of {goal} as "
            "{chosen}{aside}.")
    about_same = ("I did not choose to {action}: it has about the same {number} probability "
                  "of {goal} as {chosen}{near}{aside}.")
    q_lower = ("I did not choose to {action} because it has a Q-value of only {number}, "
               "compared to {chosen_number} for {chosen}.")
    q_higher = ("I did not choose to {action} even though it has a Q-value of {number}, "
                "compared to {chosen_number} for {chosen}.")
    q_same = "I did not choose to {action}: it has the same Q-value of {number} as {chosen}."
    q_about_same = ("I did not choose to {action}: it has about the same Q-value of {number} "
                    "as {chosen}{near}.")
    slightly_lower = ", though slightly lower"
    slightly_higher = ", even slightly higher"
    end = "."
    miscalibrated = ", though my estimates for this task have been too {way} so far."
    """The calibration hedge (the method's ECE is above the agent's `hedge_ece`)..."""
    also_miscalibrated = ". My estimates for this task have also been too {way} so far."
    """... as a second sentence where the first is hedged (thin evidence) already."""
    ways = {"optimistic": "optimistic", "pessimistic": "pessimistic"}
    here = "from here"
    at_label = "from {label}"
    at_state = "from state {state}"


Miscalibrated = Literal["optimistic", "pessimistic"]
"""Which way a method's estimates have been off (its bias), where they are hedged."""


def miscalibration(bias: float) -> Miscalibrated:
    return "optimistic" if bias > 0 else "pessimistic"


def _capital(text: str) -> str:
    return text[:1].upper() + text[1:]


def _end(miscalibrated: Miscalibrated | None, hedged: bool, words: type[English]) -> str:
    """The end of an explanation: its period, or the calibration hedge (a second sentence
    where the first carries a thin-evidence hedge already)."""
    if miscalibrated is None:
        return words.end
    way = words.ways[miscalibrated]
    return (words.also_miscalibrated if hedged else words.miscalibrated).format(way=way)


@dataclass(frozen=True)
class Templates:
    """An agent's sentences: its own words (goal, action phrases) in the renderer's templates.

    The methods give one sentence; `sentence_pieces` gives a batch's, from the same templates.
    """

    goal: str
    """What success means, as a gerund phrase: "reaching the table"."""
    phrases: tuple[str, ...]
    """One infinitive phrase per action: "move to the right"."""
    gerunds: tuple[str, ...]
    """The same phrases as gerunds: "moving to the right"."""
    words: type[English] = English
    """The templates of the language spoken."""

    @classmethod
    def from_phrases(cls, goal: str, phrases: Sequence[str],
                     gerunds: Sequence[str | None] | None = None) -> Templates:
        given = list(gerunds) if gerunds is not None else [None] * len(phrases)
        if len(given) != len(phrases):
            raise ValueError("give one gerund per action phrase (or None to derive it)")
        ger = tuple(g.strip() if g else gerund(p) for p, g in zip(phrases, given, strict=True))
        return cls(goal.strip(), tuple(p.strip() for p in phrases), ger)

    def _hedge(self, evidence: int, place: str) -> str:
        w = self.words
        if evidence == 0:
            return w.never_tried.format(place=place)
        if evidence == 1:
            return w.tried_once.format(place=place)
        return w.tried_times.format(count=evidence, place=place)

    def chosen(self, a: int, value: float, style: Style = "probability",
               thin_evidence: int | None = None, place: str = English.here,
               best: tuple[int, float] | None = None,
               miscalibrated: Miscalibrated | None = None) -> str:
        """Why action `a` was chosen; `thin_evidence` (a count) hedges the sentence, and so
        does `miscalibrated` (probabilities only).

        `best` is the compared alternative with the highest value (its index and value): a
        chosen action below it, or at 0%, is worded with "although", not "because".
        """
        w = self.words
        fmt = format_q if style == "q_value" else format_percent
        c = fmt(value)
        b_text = fmt(best[1]) if best is not None else None
        better = best is not None and b_text != c and best[1] > value
        tail = (w.better.format(other=self.gerunds[best[0]], number=b_text)
                if better and best is not None else "")
        if style == "q_value":
            if not better:
                return w.q_chosen.format(action=self.phrases[a], number=c, end=w.end)
            return w.q_chosen_below.format(action=self.phrases[a], number=c, better=tail,
                                           end=w.end)
        hedge = None if thin_evidence is None else self._hedge(thin_evidence, place)
        if not better and c != "0%":
            return w.chosen.format(
                action=self.phrases[a], a_number=f"{article(c)} {c}", goal=self.goal,
                though="" if hedge is None else w.though.format(hedge=hedge),
                end=_end(miscalibrated, hedge is not None, w))
        return w.chosen_below.format(
            action=self.phrases[a], a_number=f"{article(c)} {c}", goal=self.goal,
            aside="" if hedge is None else w.aside.format(hedge=hedge), better=tail,
            end=_end(miscalibrated, False, w))

    def ended(self, kind: int, place: str = English.here,
              miscalibrated: Miscalibrated | None = None) -> str:
        """A terminal state (`kind` 1: the goal, 2: a failure, 3: unknown), where no action
        changes anything."""
        return self.words.ended.format(place=place, ending=self._ending(kind),
                                       end=_end(miscalibrated, False, self.words))

    def _ending(self, kind: int) -> str:
        w = self.words
        return {1: w.ended_in.format(goal=self.goal),
                2: w.ended_without.format(goal=self.goal)}.get(kind, "")

    def unchanged(self, other: int) -> str:
        """The counterfactual of a terminal state: the other action changes nothing either."""
        return self.words.unchanged.format(Other=_capital(self.gerunds[other]))

    def counterfactual(self, other: int, other_value: float, chosen: int, chosen_value: float,
                       style: Style = "probability", thin_evidence: int | None = None,
                       place: str = English.here) -> str:
        """Why action `other` was not chosen, compared to the chosen one."""
        w = self.words
        fmt = format_q if style == "q_value" else format_percent
        o, c = fmt(other_value), fmt(chosen_value)
        slots = {"action": self.phrases[other], "chosen": self.gerunds[chosen],
                 "number": o, "chosen_number": c, "goal": self.goal}
        # Equal as printed but not equal: "about the same", and which way the difference goes.
        near = ("" if other_value == chosen_value else
                w.slightly_lower if other_value < chosen_value else w.slightly_higher)
        if style == "q_value":
            if o == c:
                return (w.q_about_same if near else w.q_same).format(near=near, **slots)
            return (w.q_lower if other_value < chosen_value else w.q_higher).format(**slots)
        aside = ("" if thin_evidence is None
                 else w.aside.format(hedge=self._hedge(thin_evidence, place)))
        if o == c:
            return (w.about_same if near else w.same).format(near=near, aside=aside, **slots)
        return (w.lower if other_value < chosen_value else w.higher).format(
            a_number=f"{article(o)} {o}", aside=aside, **slots)


_PERCENTS = np.array([f"{k / 10:.1f}".removesuffix(".0") + "%" for k in range(1001)],
                     dtype=object)
"""format_percent's every possible output, indexed by the per-mille code."""
_ART_PERCENTS = np.array([f"{article(x)} {x}" for x in _PERCENTS], dtype=object)
_CODE_OF = {x: k for k, x in enumerate(_PERCENTS.tolist())}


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


@functools.cache
def _parsed(template: str) -> tuple[tuple[str, str | None], ...]:
    return tuple((literal, name) for literal, name, _, _ in string.Formatter().parse(template))


def fill(template: str, n: int, **slots: Any) -> NDArray[np.object_]:
    """`template` filled for n rows at once: each slot a str (every row's) or n strings."""
    cols: list[Any] = []
    for literal, name in _parsed(template):
        if literal:
            cols.append([literal] * n)
        if name is not None:
            v = slots[name]
            cols.append([v] * n if isinstance(v, str) else
                        v.tolist() if isinstance(v, np.ndarray) else list(v))
    return _obj(list(map("".join, zip(*cols, strict=True))) if cols else [""] * n)


def sentence_pieces(
    templates: Templates,
    chosen: NDArray[np.int64],
    compared: Sequence[int],
    values: NDArray[np.float64],
    style: Style = "probability",
    evidence: NDArray[np.int64] | None = None,
    min_evidence: int = 10,
    places: NDArray[np.object_] | None = None,
    ends: NDArray[np.int64] | None = None,
    miscalibrated: Miscalibrated | None = None,
) -> tuple[NDArray[np.object_], NDArray[np.object_]]:
    """The sentences of a batch: (N, 1) explanations, (N, K-1, 1) counterfactuals.

    The same sentences as `Templates.chosen` and `Templates.counterfactual`, from the same
    templates, filled for the whole batch at once (the choice of template by array masks).
    `places` (N,) holds "from room 0"-style strings for the hedges ("from here" if None).
    `ends` (N,) marks terminal states as `Templates.ended` numbers them (0: not terminal).
    """
    w = templates.words
    chosen = np.asarray(chosen, dtype=np.int64)
    values = np.asarray(values, dtype=np.float64)
    n, k = values.shape
    comp = np.asarray(list(compared), dtype=np.int64)
    col = np.full(max(int(comp.max()), int(chosen.max(initial=0))) + 1, -1, dtype=np.int64)
    col[comp] = np.arange(k)
    jc = col[chosen]
    rows = np.arange(n)
    phr, ger = _obj(templates.phrases), _obj(templates.gerunds)
    goal = templates.goal
    q_style = style == "q_value"
    if q_style:  # the paper's baseline wording: never hedged
        miscalibrated = None
        codes, q_table = _q_codes(values)
        num_o = q_table[codes]
        art_o = num_o
    else:
        codes = percent_codes(values)
        num_o, art_o = _PERCENTS[codes], _ART_PERCENTS[codes]
    num_c = num_o[rows, jc]
    code_c = codes[rows, jc]
    thin = np.full((n, k), -1, dtype=np.int64)
    if evidence is not None and not q_style:
        ev = np.asarray(evidence, dtype=np.int64)
        thin = np.where(ev < min_evidence, ev, -1)
    place_of = (np.full(n, w.here, dtype=object) if places is None
                else np.asarray(places, dtype=object))

    def hedges(counts: NDArray[np.int64], where: NDArray[np.bool_], frame: str,
               row: NDArray[np.int64]) -> NDArray[np.object_]:
        """`frame` (English.though or .aside) around the thin-evidence hedge where `where`."""
        out = np.full(where.shape, "", dtype=object)
        for kind, template in ((0, w.never_tried), (1, w.tried_once), (2, w.tried_times)):
            m = where & (np.minimum(counts, 2) == kind)
            if m.any():
                c = counts[m]
                said = fill(template, len(c), place=place_of[row[m]],
                            count=[str(x) for x in c.tolist()])
                out[m] = fill(frame, len(c), hedge=said)
        return out

    others = np.arange(k)[None, :] != jc[:, None]
    # The best compared alternative of each row (the first of equals), for "although".
    masked = np.where(others, values, -np.inf)
    jb = np.argmax(masked, axis=1)
    has_other = others.any(axis=1)
    better = has_other & (masked[rows, jb] > values[rows, jc]) & (codes[rows, jb] != code_c)
    although = better if q_style else better | (code_c == 0)
    tail = np.full(n, "", dtype=object)
    if better.any():
        tail[better] = fill(w.better, int(better.sum()), other=ger[comp[jb[better]]],
                            number=num_o[rows, jb][better])
    thin_c = thin[rows, jc]
    hedged = thin_c >= 0
    end = np.full(n, w.end, dtype=object)
    if miscalibrated is not None:
        end[:] = _end(miscalibrated, False, w)
        end[hedged & ~although] = _end(miscalibrated, True, w)
    expl = np.empty(n, dtype=object)
    slots: dict[str, Any] = {
        "action": phr[chosen], "number": num_c, "a_number": art_o[rows, jc], "goal": goal,
        "better": tail, "end": end,
        "though": hedges(thin_c, hedged & ~although, w.though, rows),
        "aside": hedges(thin_c, hedged & although, w.aside, rows)}
    kinds = ((w.q_chosen, ~although), (w.q_chosen_below, although)) if q_style else (
        (w.chosen, ~although), (w.chosen_below, although))
    for template, m in kinds:
        if m.any():
            expl[m] = fill(template, int(m.sum()), **{s: v if isinstance(v, str) else v[m]
                                                      for s, v in slots.items()})

    same = codes == code_c[:, None]
    exact = values == values[rows, jc][:, None]
    lower = values < values[rows, jc][:, None]
    variant = np.where(same, np.where(exact, 2, np.where(lower, 3, 4)), np.where(lower, 0, 1))
    row_of = np.broadcast_to(rows[:, None], (n, k))
    near = np.array(["", "", "", w.slightly_lower, w.slightly_higher], dtype=object)[variant]
    cf_slots: dict[str, Any] = {"action": np.broadcast_to(phr[comp][None, :], (n, k)),
                "chosen": np.broadcast_to(ger[chosen][:, None], (n, k)),
                "number": num_o, "a_number": art_o,
                "chosen_number": np.broadcast_to(num_c[:, None], (n, k)), "goal": goal,
                "near": near, "aside": hedges(thin, (thin >= 0) & others, w.aside, row_of)}
    cf_templates = ((w.q_lower, w.q_higher, w.q_same, w.q_about_same, w.q_about_same)
                    if q_style else (w.lower, w.higher, w.same, w.about_same, w.about_same))
    cf = np.empty((n, k), dtype=object)
    for v, template in enumerate(cf_templates):
        m = others & (variant == v)
        if m.any():
            cf[m] = fill(template, int(m.sum()), **{s: x if isinstance(x, str) else x[m]
                                                    for s, x in cf_slots.items()})
    if ends is not None:
        kinds_e = np.asarray(ends, dtype=np.int64)
        ended = kinds_e > 0
        if ended.any():
            endings = _obj([templates._ending(x) for x in range(4)])
            expl[ended] = fill(w.ended, int(ended.sum()), place=place_of[ended],
                               ending=endings[np.minimum(kinds_e[ended], 3)], end=end[ended])
            unchanged = _obj([templates.unchanged(b) for b in comp.tolist()])
            cf[ended] = unchanged[None, :]
    return expl[:, None], cf[others].reshape(n, k - 1, 1)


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
    miscalibrated: Miscalibrated | None = None,
) -> tuple[list[str], list[list[str]]]:
    """Sentences for a batch: one explanation and len(compared) - 1 counterfactuals per row.

    `chosen` (N,) holds action indices (each one of `compared`), `values` (N, K) the number
    each sentence quotes (P or Q) for the compared actions, `evidence` (N, K) how many times
    each pair was tried (a count under `min_evidence` hedges the sentence); row i's place is
    `places[place_index[i]]` ("from here" without either; state `place_index[i]` without
    places); `ends` (N,) marks terminal states
    (`Templates.ended`'s kinds, 0 for the others); `miscalibrated` hedges every explanation
    (probabilities only) with the way the method's estimates have been off.
    """
    n = len(np.asarray(chosen))
    where = (np.zeros(n, dtype=np.int64) if place_index is None
             else np.asarray(place_index, dtype=np.int64))
    if style == "q_value":
        miscalibrated = None
    words = templates.words
    if n <= 4:  # a few rows: one row at a time is quicker than setting up arrays
        return _explain_few(templates, chosen, compared, values, style, evidence, min_evidence,
                            places, place_index, where, ends, miscalibrated)
    place_strings = None
    if places is not None or place_index is not None:
        uniq, inverse = np.unique(where, return_inverse=True)
        place_strings = _obj([_place(words, places, int(i)) for i in uniq.tolist()])[
            inverse.reshape(-1)]
    expl, cf = sentence_pieces(templates, chosen, compared, values, style, evidence,
                               min_evidence, place_strings, ends=ends,
                               miscalibrated=miscalibrated)
    return expl[:, 0].tolist(), cf[:, :, 0].tolist()


def _place(words: type[English], places: Sequence[str] | None, i: int) -> str:
    """Where a hedge says it tried: the state's label, else its number."""
    return (words.at_label.format(label=places[i]) if places else
            words.at_state.format(state=i))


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
                 place_index: NDArray[np.int64] | None, where: NDArray[np.int64],
                 ends: NDArray[np.int64] | None,
                 miscalibrated: Miscalibrated | None) -> tuple[list[str], list[list[str]]]:
    col_of = {a: j for j, a in enumerate(compared)}
    words = templates.words
    explanations, counterfactuals = [], []
    for i, a in enumerate(np.asarray(chosen).tolist()):
        j = col_of[a]
        vals = np.asarray(values[i], dtype=np.float64).tolist()
        place = (_place(words, places, int(where[i]))
                 if places is not None or place_index is not None else words.here)
        end = int(ends[i]) if ends is not None else 0
        if end:
            explanations.append(templates.ended(end, place, miscalibrated))
            counterfactuals.append([templates.unchanged(b) for b in compared if b != a])
            continue
        thin: list[int | None] = [None] * len(vals)
        if evidence is not None and style != "q_value":
            thin = [None if e >= min_evidence else int(e) for e in np.asarray(evidence[i]).tolist()]
        explanations.append(templates.chosen(a, vals[j], style, thin[j], place,
                                             best_other(compared, vals, a), miscalibrated))
        counterfactuals.append([
            templates.counterfactual(b, vals[jb], a, vals[j], style, thin[jb], place)
            for jb, b in enumerate(compared) if b != a])
    return explanations, counterfactuals
