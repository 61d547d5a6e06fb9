"""The helper thread of a run (flexmodal.threads): its setting and in_two."""

from __future__ import annotations

import pytest

from flexmodal.threads import helper_threads, in_two


@pytest.fixture
def restore_threads():
    before = helper_threads()
    yield
    helper_threads(before)


def test_setting_is_one_or_two(restore_threads):
    assert helper_threads(1) == 1 and helper_threads() == 1
    assert helper_threads(2) == 2
    for bad in (0, 3, 2.0, True, "2"):
        with pytest.raises(ValueError, match="helper threads must be 1 or 2"):
            helper_threads(bad)


def test_in_two_runs_both_and_raises_the_helpers_error():
    done = []
    in_two(lambda: done.append("first"), lambda: done.append("second"))
    assert sorted(done) == ["first", "second"]
    with pytest.raises(KeyError, match="helper"):
        in_two(lambda: None, lambda: {}["helper"])
    with pytest.raises(ZeroDivisionError):  # the first's own error, after the helper has finished
        in_two(lambda: 1 / 0, lambda: done.append("third"))
    assert done[-1] == "third"


def test_usable_cpus_is_the_affinity_where_there_is_one():
    import os

    from flexmodal.threads import usable_cpus

    n = usable_cpus()
    assert 1 <= n <= (os.cpu_count() or 1)
    if hasattr(os, "sched_getaffinity"):
        assert n == len(os.sched_getaffinity(0))
