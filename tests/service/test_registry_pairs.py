"""The text of stored episodes: what json.dumps gives, whatever the size of the state space."""

import itertools
import json

import numpy as np
import pytest

from service.registry.episodes import _PAIR_TEXTS_MAX, _pairs_json


@pytest.mark.parametrize("shape", [(7, 3), (1, 1), (_PAIR_TEXTS_MAX // 4, 4),
                                   (_PAIR_TEXTS_MAX, 3), (10**9, 5)],
                         ids=["small", "one pair", "at the table's limit", "beyond it", "huge"])
def test_pairs_text_is_json_dumps_text(shape):
    n, k = shape
    rng = np.random.default_rng(n)
    lengths = [0, 1, 5, 0, 40, 2]
    states = rng.integers(0, n, sum(lengths))
    states[:2] = [0, n - 1]  # the first and last states of the space
    actions = rng.integers(0, k, sum(lengths))
    bounds = [0, *itertools.accumulate(lengths)]
    texts = _pairs_json(states * k + actions, bounds, shape)
    pairs = np.stack([states, actions], axis=1).tolist()
    assert texts == [json.dumps(pairs[i:j]) for i, j in itertools.pairwise(bounds)]
