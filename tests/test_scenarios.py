import pytest

from placebot.dataset.pairs import STUDY_PAIRS, Pair
from placebot.evaluation.errors import EvaluationError
from placebot.evaluation.scenarios import SCENARIOS, parse_scenarios, training_pairs


@pytest.mark.parametrize("test", STUDY_PAIRS, ids=lambda p: p.key)
def test_no_test_object_or_area_leaks_into_a_new_training_set(test):
    neno = training_pairs("NENO", test)
    assert all(p.object != test.object and p.area != test.area for p in neno)
    assert all(p.area == test.area and p.object != test.object for p in training_pairs("SENO", test))
    assert all(p.object == test.object and p.area != test.area for p in training_pairs("NESO", test))
    assert training_pairs("SESO", test) == (test,)
    for s in ("SENO", "NESO", "NENO"):
        assert test not in training_pairs(s, test)


def test_the_training_sets_are_exactly_the_paper_s():
    t = Pair("plate", "rack-1")
    assert {p.key for p in training_pairs("SENO", t)} == {"mug:rack-1", "martini:rack-1", "bowl:rack-1"}
    assert {p.key for p in training_pairs("NESO", t)} == {"plate:rack-2", "plate:rack-3", "plate:flat"}
    neno = {p.key for p in training_pairs("NENO", t)}
    assert len(neno) == 27 - 4 - 4 + 1  # all pairs but those with the plate or rack-1
    # every pair is in exactly one scenario of each test pair, or is the test pair's object/area mix
    for test in STUDY_PAIRS:
        sets = [set(training_pairs(s, test)) for s in SCENARIOS]
        assert sum(len(s) for s in sets) == 27 and set().union(*sets) == set(STUDY_PAIRS)


def test_unavailable_scenarios_are_empty():
    assert training_pairs("SENO", Pair("martini", "stemware-holder")) == ()  # the paper's "-"


def test_parse_scenarios():
    assert parse_scenarios("neno,SESO") == ("SESO", "NENO")
    assert parse_scenarios(None) == SCENARIOS
    with pytest.raises(EvaluationError, match="unknown scenario 'XYZ'; valid: 'SESO', 'SENO', 'NESO', 'NENO'"):
        parse_scenarios("XYZ")
    with pytest.raises(EvaluationError, match="unknown scenario 'ABC'; valid:"):
        training_pairs("ABC", Pair("plate", "flat"))
