"""The bag of words without scikit-learn (``observe/counting.py``) counts what ``CountVectorizer`` counts.

:func:`~spcomapgan.observe.counting.count_words` (``map-session``'s bag of words) against
:func:`~spcomapgan.observe.counts.bag_of_words` (scikit-learn's ``CountVectorizer``, the pipeline's)
on random utterances -- words, stop words, apostrophes, curly quotes, digits, accents, kana,
punctuation -- with every ``stop_words`` option and fixed vocabularies: the same vocabulary in
the same order and the same counts, or the same error. Also on the recorded SIGVerse utterances.
"""

from __future__ import annotations

import random
import warnings

import numpy as np
import pytest
from conftest import shared_dataset
from scipy import sparse

from spcomapgan.observe import counting, counts
from spcomapgan.observe.counting import ENGLISH_STOP_WORDS, count_words
from spcomapgan.observe.counts import bag_of_words

PIECES = ["kitchen", "Kitchen", "KITCHEN", "living", "room", "john's", "John\u2019s", "mary\u2018s", "it's", "'tis",
          "don't", "the", "this", "is", "a", "an", "here", "we", "are", "in", "there", "tv", "TV2", "42", "3d",
          "caf\u00e9", "\u00c9t\u00e9", "\u30ad\u30c3\u30c1\u30f3", "wash_room", "shower-room", "x'", "'", "''", ",", ".",
          "!", "?", " ", "  ", "\t", "\n", "-", "_", "bed", "toilet", "restroom", "of", "and", "via", "ltd", "\u00df"]


def random_utterances(rng: random.Random, n: int) -> list[str]:
    out = []
    for _ in range(n):
        k = rng.choice([0, 1, 1, 2, 3, 5, 8])
        sep = rng.choice([" ", "", " , "])
        out.append(sep.join(rng.choice(PIECES) for _ in range(k)))
    return out


def assert_same(words, **kwargs):
    """count_words(words, **kwargs) equals bag_of_words(words, sparse_output=True, **kwargs), or both raise."""
    try:
        with warnings.catch_warnings(record=True) as seen_sk:
            warnings.simplefilter("always")
            want_x, want_v = bag_of_words(words, sparse_output=True, **kwargs)
    except ValueError as exc:
        with pytest.raises(ValueError) as got:
            count_words(words, **kwargs)
        assert str(got.value) == str(exc)
        return
    with warnings.catch_warnings(record=True) as seen_ours:
        warnings.simplefilter("always")
        got_x, got_v = count_words(words, **kwargs)
    assert [str(w.message) for w in seen_ours] == [str(w.message) for w in seen_sk]
    assert got_v == want_v
    assert sparse.issparse(got_x) and got_x.dtype == np.int64 and got_x.shape == want_x.shape
    np.testing.assert_array_equal(got_x.toarray(), want_x.toarray())


def test_english_stop_words_are_scikit_learns():
    from sklearn.feature_extraction.text import ENGLISH_STOP_WORDS as SKLEARN

    assert ENGLISH_STOP_WORDS == SKLEARN and len(ENGLISH_STOP_WORDS) == 318


@pytest.mark.parametrize("stop_words", ["templates", "english", None, ["Kitchen", "room", "don't"], ["living room", "bed"], []])
def test_count_words_equals_count_vectorizer_on_random_text(stop_words):
    rng = random.Random(hash(str(stop_words)) % 1000)
    for _ in range(150):
        assert_same(random_utterances(rng, rng.randint(1, 12)), stop_words=stop_words)


def test_count_words_fixed_vocabulary_equals_count_vectorizer():
    rng = random.Random(7)
    vocabularies = [["kitchen"], ["TV", "kitchen", "john's", "missing", "caf\u00e9"], ["bed", "the", "is"], [],
                    ["kitchen", "KITCHEN"], ["x y"]]
    for vocabulary in vocabularies:
        for _ in range(40):
            assert_same(random_utterances(rng, rng.randint(1, 8)), vocabulary=vocabulary)


@pytest.mark.parametrize("words", [[], ["", "", ""], ["the a an", "is"], "kitchen"])
def test_count_words_edge_cases(words):
    assert_same(words)
    assert_same(words, stop_words="english")


def test_bad_stop_words_are_refused_alike():
    for bad in ("french", ["ok", ""], [3]):
        assert_same(["kitchen"], stop_words=bad)


def test_count_words_on_the_recorded_sessions():
    from spcomapgan.sessions.session import read_session

    root = shared_dataset("spcomapping_sigverse")
    for home in ("room1dk5", "room1ldk4"):
        utterances = list(read_session(root / home, None).utterances)
        assert len(utterances) > 10
        for stop_words in ("english", "templates"):
            assert_same(utterances, stop_words=stop_words)


def test_counts_reexports_the_light_functions():
    assert counts.aggregate is counting.aggregate
    assert counts.to_counts is counting.to_counts
    assert counts.MAX_COUNT == counting.MAX_COUNT
