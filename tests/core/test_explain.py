import numpy as np
import pytest

from xrl_core.explain import (
    Templates,
    article,
    best_other,
    explain_rows,
    format_percent,
    format_q,
    gerund,
    sentence_pieces,
)

NAV = Templates.from_phrases("reaching the table",
                             ["move to the left", "move to the right", "stay in the same room"])


@pytest.mark.parametrize(("phrase", "expected"), [
    ("move to the right", "moving to the right"),
    ("stay in the same room", "staying in the same room"),
    ("grab the object", "grabbing the object"),
    ("put it down", "putting it down"),
    ("open the door", "opening the door"),
    ("wait", "waiting"),
    ("go left", "going left"),
    ("see", "seeing"),
    ("lie down", "lying down"),
    ("Rotate", "Rotating"),
])
def test_gerund(phrase, expected):
    assert gerund(phrase) == expected


@pytest.mark.parametrize(("p", "text"), [
    (0.958, "95.8%"), (1.0, "100%"), (0.0, "0%"), (0.048, "4.8%"), (0.5, "50%"),
    (0.99996, "99.9%"), (0.00001, "0.1%"),
])
def test_format_percent(p, text):
    assert format_percent(p) == text


@pytest.mark.parametrize(("q", "text"), [
    (0.744, "0.744"), (1.0, "1"), (-0.181, "-0.181"), (0.74449, "0.744"), (-0.0001, "0"),
    (2.5, "2.5"),
])
def test_format_q(q, text):
    assert format_q(q) == text


@pytest.mark.parametrize(("number", "word"), [
    ("80%", "an"), ("8.5%", "an"), ("11%", "an"), ("18.2%", "an"), ("95.8%", "a"),
    ("100%", "a"), ("1%", "a"), ("110%", "a"),
])
def test_article(number, word):
    assert article(number) == word


def test_the_papers_sentences():
    assert NAV.chosen(1, 0.958) == (
        "I chose to move to the right because it has a 95.8% probability of reaching the table.")
    assert NAV.counterfactual(0, 0.048, 1, 0.958) == (
        "I did not choose to move to the left because it has only a 4.8% probability of "
        "reaching the table, compared to 95.8% for moving to the right.")
    assert NAV.chosen(1, 0.744, "q_value") == (
        "I chose to move to the right because it has a Q-value of 0.744.")
    assert NAV.chosen(0, 1.0, "q_value") == (
        "I chose to move to the left because it has a Q-value of 1.")
    assert NAV.chosen(0, 1.0) == (
        "I chose to move to the left because it has a 100% probability of reaching the table.")


def test_counterfactual_wording_follows_the_comparison():
    higher = NAV.counterfactual(2, 0.99, 1, 0.9)
    assert higher.startswith("I did not choose to stay in the same room even though it has a 99%")
    same = NAV.counterfactual(2, 0.9, 1, 0.9)
    assert same == ("I did not choose to stay in the same room: it has the same 90% probability "
                    "of reaching the table as moving to the right.")
    q_lower = NAV.counterfactual(0, -0.51, 1, 0.86, "q_value")
    assert q_lower == ("I did not choose to move to the left because it has a Q-value of only "
                       "-0.51, compared to 0.86 for moving to the right.")


def test_thin_evidence_is_said():
    assert NAV.chosen(1, 0.8, thin_evidence=3, place="from room 0") == (
        "I chose to move to the right because it has an 80% probability of reaching the table, "
        "though I have tried it only 3 times from room 0, so I am not sure yet.")
    assert "tried it only once" in NAV.chosen(1, 0.8, thin_evidence=1)
    assert "never tried it from here, so this is only a guess" in NAV.chosen(1, 0.8,
                                                                              thin_evidence=0)
    cf = NAV.counterfactual(0, 0.1, 1, 0.8, thin_evidence=2, place="from room 0")
    assert cf.endswith("(I have tried it only 2 times from room 0, so I am not sure yet).")
    # The paper's baseline wording is kept word for word: never hedged.
    assert NAV.chosen(1, 0.744, "q_value", thin_evidence=0) == (
        "I chose to move to the right because it has a Q-value of 0.744.")


def test_templates_come_from_the_agents_words_only():
    sorting = Templates.from_phrases("sorting all the objects", ["grab the object", "move left"],
                                     [None, "heading left"])
    s = sorting.chosen(0, 0.59)
    assert s == "I chose to grab the object because it has a 59% probability of sorting all the " \
                "objects."
    assert sorting.counterfactual(1, 0.38, 0, 0.59).endswith("compared to 59% for grabbing the "
                                                             "object.")
    assert sorting.counterfactual(0, 0.38, 1, 0.59).endswith("for heading left.")
    for word in ("table", "room", "right"):
        assert word not in s
    with pytest.raises(ValueError):
        Templates.from_phrases("x", ["a", "b"], ["a-ing"])


def test_explain_rows_matches_one_row_at_a_time():
    rng = np.random.default_rng(0)
    n = 500
    values = rng.choice([0.1, 0.5, 0.9, 0.958], size=(n, 3))
    chosen = rng.integers(0, 3, size=n)
    evidence = rng.choice([0, 3, 50], size=(n, 3))
    where = rng.integers(0, 2, size=n)
    places = ["room 0", "room 1"]
    expl, cfs = explain_rows(NAV, chosen, [0, 1, 2], values, "probability", evidence, 10,
                             places, where)
    assert len(expl) == len(cfs) == n
    for i in range(n):
        a = int(chosen[i])
        thin = [None if e >= 10 else int(e) for e in evidence[i]]
        place = "from " + places[where[i]]
        assert expl[i] == NAV.chosen(a, values[i, a], "probability", thin[a], place,
                                     best_other([0, 1, 2], values[i].tolist(), a))
        assert cfs[i] == [NAV.counterfactual(b, values[i, b], a, values[i, a], "probability",
                                             thin[b], place) for b in range(3) if b != a]


def test_explain_rows_restricted_actions_and_q_style():
    values = np.array([[0.7, -0.2]])
    expl, cfs = explain_rows(NAV, np.array([1]), [1, 2], values[:, ::-1], "q_value")
    assert expl == ["I chose to move to the right, although it has a Q-value of only -0.2; "
                    "staying in the same room has 0.7."]
    assert cfs == [["I did not choose to stay in the same room even though it has a Q-value of "
                    "0.7, compared to -0.2 for moving to the right."]]


@pytest.mark.parametrize("style", ["probability", "q_value"])
def test_vectorised_sentences_equal_the_scalar_ones_on_awkward_numbers(style):
    rng = np.random.default_rng(1)
    n = 400
    awkward = [0.0, 1.0, 0.9585, 0.95849999, 0.00005, 0.0004, 0.99995, 0.9996, 0.8, 0.1115,
               0.125, 0.5, -0.181, 0.7445]
    values = np.where(rng.random((n, 3)) < 0.5, rng.random((n, 3)),
                      rng.choice(awkward, size=(n, 3)))
    if style == "q_value":
        values = values * 4 - 2
    values[::7, 2] = values[::7, 0]  # ties between actions: "the same ... as"
    chosen = rng.choice([0, 2], size=n)
    evidence = rng.choice([0, 1, 5, 50], size=(n, 2))
    expl, cfs = explain_rows(NAV, chosen, [0, 2], values[:, [0, 2]], style, evidence, 10)
    for i in range(n):
        a = int(chosen[i])
        j = 0 if a == 0 else 1
        b, jb = (2, 1) if a == 0 else (0, 0)
        thin = [None if style == "q_value" or e >= 10 else int(e) for e in evidence[i]]
        assert expl[i] == NAV.chosen(a, values[i, a], style, thin[j],
                                     best=(b, values[i, b]))
        assert cfs[i] == [NAV.counterfactual(b, values[i, b], a, values[i, a], style, thin[jb])]


def test_few_rows_and_many_rows_agree():
    rng = np.random.default_rng(2)
    values = rng.random((50, 3))
    chosen = rng.integers(0, 3, 50)
    evidence = rng.choice([0, 2, 40], size=(50, 3))
    places, where = ["room 0", "room 1"], rng.integers(0, 2, 50)
    many = explain_rows(NAV, chosen, [0, 1, 2], values, "probability", evidence, 10, places,
                        where)
    for i in range(0, 50, 3):
        few = explain_rows(NAV, chosen[i:i + 3], [0, 1, 2], values[i:i + 3], "probability",
                           evidence[i:i + 3], 10, places, where[i:i + 3])
        assert few == (many[0][i:i + 3], many[1][i:i + 3])


def test_a_chosen_action_at_zero_or_below_an_alternative_says_although():
    # The demo's room 4 with `right` chosen: 0%, where moving left has 100%.
    assert NAV.chosen(1, 0.0, best=(0, 1.0)) == (
        "I chose to move to the right, although it has only a 0% probability of reaching the "
        "table; moving to the left has 100%.")
    assert NAV.chosen(1, 0.0, thin_evidence=3, place="from room 4", best=(0, 0.48)) == (
        "I chose to move to the right, although it has only a 0% probability of reaching the "
        "table (I have tried it only 3 times from room 4, so I am not sure yet); moving to the "
        "left has 48%.")
    assert NAV.chosen(2, 0.5, best=(0, 0.9)).startswith(
        "I chose to stay in the same room, although it has only a 50% probability")
    # 0% with nothing better: no comparison, still not "because".
    assert NAV.chosen(0, 0.0, best=(1, 0.0)) == (
        "I chose to move to the left, although it has only a 0% probability of reaching the "
        "table.")
    assert NAV.chosen(1, -0.657, "q_value", best=(0, 1.0)) == (
        "I chose to move to the right, although it has a Q-value of only -0.657; moving to the "
        "left has 1.")
    # The best choice keeps the paper's wording; so does one equal to the best as printed.
    assert NAV.chosen(1, 0.9321, best=(0, 0.9320)).startswith("I chose to move to the right "
                                                               "because")


def test_equal_rounded_numbers_that_differ_are_about_the_same():
    assert NAV.counterfactual(0, 0.93200, 1, 0.93204) == (
        "I did not choose to move to the left: it has about the same 93.2% probability of "
        "reaching the table as moving to the right, though slightly lower.")
    assert NAV.counterfactual(0, 0.93204, 1, 0.93200).endswith(
        "as moving to the right, even slightly higher.")
    assert NAV.counterfactual(0, 0.7311, 1, 0.7314, "q_value") == (
        "I did not choose to move to the left: it has about the same Q-value of 0.731 as moving "
        "to the right, though slightly lower.")
    assert "the same 90%" in NAV.counterfactual(2, 0.9, 1, 0.9)  # truly equal: the same


def test_a_terminal_state_says_so():
    assert NAV.ended(1, "from room 5") == (
        "Nothing I do from room 5 changes anything: the task is over, and it ended in reaching "
        "the table.")
    assert NAV.ended(2, "from outside") == (
        "Nothing I do from outside changes anything: the task is over, and it ended without "
        "reaching the table.")
    assert NAV.unchanged(1) == "Moving to the right would not change anything either."
    expl, cfs = explain_rows(NAV, np.array([0]), [0, 1, 2], np.zeros((1, 3)), "probability",
                             np.zeros((1, 3), dtype=np.int64), 10, ["room 5"], np.array([0]),
                             np.array([1]))
    assert expl == [NAV.ended(1, "from room 5")]
    assert cfs == [[NAV.unchanged(1), NAV.unchanged(2)]]


@pytest.mark.parametrize("style", ["probability", "q_value"])
def test_the_byte_pieces_agree_with_the_templates_on_every_new_wording(style):
    rng = np.random.default_rng(3)
    n = 600
    base = rng.choice([0.0, 0.5, 0.93200, 0.93204, 0.9321, 1.0, 0.00004], size=(n, 3))
    values = base * 4 - 2 if style == "q_value" else base
    values[::5, 1] = values[::5, 0]
    chosen = rng.integers(0, 3, size=n)
    evidence = rng.choice([0, 3, 50], size=(n, 3))
    ends = rng.choice([0, 0, 0, 1, 2], size=n)
    places = ["room 0", "room 5"]
    where = rng.integers(0, 2, size=n)
    many = explain_rows(NAV, chosen, [0, 1, 2], values, style, evidence, 10, places, where,
                        ends)
    pieces = sentence_pieces(NAV, chosen, [0, 1, 2], values, style, evidence, 10,
                             np.array(["from " + places[i] for i in where], dtype=object),
                             ends=ends)
    assert ["".join(r) for r in pieces[0].tolist()] == many[0]
    for i in range(0, n, 4):
        few = explain_rows(NAV, chosen[i:i + 4], [0, 1, 2], values[i:i + 4], style,
                           evidence[i:i + 4], 10, places, where[i:i + 4], ends[i:i + 4])
        assert few == (many[0][i:i + 4], many[1][i:i + 4])
    seen = " ".join(many[0] + [c for row in many[1] for c in row])
    for words in ("although", "about the same", "Nothing I do", "would not change anything"):
        assert words in seen
