"""Tests of the progress reporter in :mod:`flexmodal.progress`."""

from __future__ import annotations

import io

import pytest

from flexmodal.progress import Progress, format_seconds


class FakeClock:
    """A clock that advances only when told to."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class TTY(io.StringIO):
    """A StringIO that claims to be a terminal."""

    def isatty(self) -> bool:
        return True


def lines(stream: io.StringIO) -> list[str]:
    return stream.getvalue().splitlines()


def test_forced_writes_to_stringio_with_timing() -> None:
    clock, out = FakeClock(), io.StringIO()
    with Progress(12, "converge", stream=out, force=True, clock=clock) as p:
        for n in (2, 4, 8):
            clock.now += 0.7
            p.step(f"N={n}")
    assert lines(out)[:3] == [
        "[converge] 1/12 N=2 (0.7 s elapsed, ~7.7 s left)",
        "[converge] 2/12 N=4 (1.4 s elapsed, ~7.0 s left)",
        "[converge] 3/12 N=8 (2.1 s elapsed, ~6.3 s left)",
    ]


def test_silent_when_quiet_even_if_forced() -> None:
    out = TTY()
    with Progress(3, "bench", stream=out, quiet=True, force=True) as p:
        for _ in range(3):
            p.step("x")
    assert out.getvalue() == ""
    assert not p.enabled
    assert p.count == 3


def test_silent_when_not_a_tty() -> None:
    out = io.StringIO()
    with Progress(3, "bench", stream=out) as p:
        for _ in range(3):
            p.step()
    assert out.getvalue() == ""
    assert p.count == 3


def test_writes_on_a_tty_without_force() -> None:
    out = TTY()
    with Progress(2, "sweep", stream=out, clock=FakeClock()) as p:
        p.step("a")
        p.step("b")
    assert lines(out) == [
        "[sweep] 1/2 a (0.0 s elapsed, ~0.0 s left)",
        "[sweep] 2/2 b (0.0 s elapsed)",
    ]


def test_default_stream_is_stderr(capsys: pytest.CaptureFixture[str]) -> None:
    with Progress(1, "bench", force=True) as p:
        p.step("done")
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("[bench] 1/1 done (")


def test_rate_limited_but_last_step_always_shown() -> None:
    clock, out = FakeClock(), io.StringIO()
    with Progress(100, "sweep", stream=out, force=True, clock=clock) as p:
        for i in range(100):
            clock.now += 0.05  # 20 steps per second
            p.step(f"i={i}")
    got = lines(out)
    # 5 s of work at <= 2 lines per second: the first, about one per 0.5 s, and the last.
    assert 9 <= len(got) <= 12
    assert got[0].startswith("[sweep] 1/100 i=0 ")
    assert got[-1] == "[sweep] 100/100 i=99 (5.0 s elapsed)"
    assert p.count == 100


def test_fast_steps_print_first_and_last_only() -> None:
    out = io.StringIO()
    with Progress(1000, "bench", stream=out, force=True, clock=FakeClock()) as p:
        for _ in range(1000):
            p.step()
    assert [line.split(" (")[0] for line in lines(out)] == ["[bench] 1/1000", "[bench] 1000/1000"]


def test_min_interval_zero_prints_every_step() -> None:
    out = io.StringIO()
    with Progress(5, "x", stream=out, force=True, min_interval=0, clock=FakeClock()) as p:
        for _ in range(5):
            p.step()
    assert len(lines(out)) == 5


def test_counts_correctly_and_elapsed() -> None:
    clock = FakeClock()
    p = Progress(4, "count", stream=io.StringIO(), clock=clock)
    with p:
        clock.now += 3.0
        for _ in range(4):
            p.step()
    assert p.count == 4
    assert p.elapsed == pytest.approx(3.0)


def test_total_zero_is_fine() -> None:
    out = io.StringIO()
    with Progress(0, "empty", stream=out, force=True) as p:
        pass
    assert out.getvalue() == ""
    assert p.count == 0


def test_more_steps_than_total_do_not_fail() -> None:
    out = io.StringIO()
    with Progress(0, "over", stream=out, force=True, min_interval=0, clock=FakeClock()) as p:
        p.step("extra")
    assert lines(out) == ["[over] 1/0 extra (0.0 s elapsed)"]


def test_stopping_early_reports_where() -> None:
    clock, out = FakeClock(), io.StringIO()
    with (
        pytest.raises(RuntimeError),
        Progress(10, "converge", stream=out, force=True, clock=clock) as p,
    ):
        for n in range(10):
            clock.now += 0.1
            p.step(f"N={n}")
            if n == 3:
                raise RuntimeError("solver failed")
    assert lines(out) == [
        "[converge] 1/10 N=0 (0.1 s elapsed, ~0.9 s left)",
        "[converge] 4/10 N=3 (0.4 s elapsed, stopped)",
    ]


def test_no_stopped_line_when_last_step_was_shown() -> None:
    out = io.StringIO()
    with Progress(10, "x", stream=out, force=True, min_interval=0, clock=FakeClock()) as p:
        p.step()
    assert len(lines(out)) == 1


def test_broken_stream_does_not_stop_the_work() -> None:
    out = TTY()
    p = Progress(3, "x", stream=out, min_interval=0)
    out.close()
    with p:
        for _ in range(3):
            p.step()
    assert p.count == 3
    assert not p.enabled


def test_stream_without_isatty_is_not_a_terminal() -> None:
    class Sink:
        def __init__(self) -> None:
            self.text = ""

        def write(self, s: str) -> None:
            self.text += s

        def flush(self) -> None:
            pass

    sink = Sink()
    with Progress(1, "x", stream=sink) as p:  # type: ignore[arg-type]
        p.step()
    assert sink.text == ""
    with Progress(1, "x", stream=sink, force=True) as p:  # type: ignore[arg-type]
        p.step()
    assert sink.text.startswith("[x] 1/1")


@pytest.mark.parametrize("total", [-1, 2.5, True, "3"])
def test_bad_total(total: object) -> None:
    with pytest.raises(ValueError, match="total must be an integer >= 0"):
        Progress(total, "x")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("seconds", "text"),
    [
        (0.0, "0.0 s"),
        (2.14, "2.1 s"),
        (59.9, "59.9 s"),
        (59.97, "1 min 00 s"),
        (65.4, "1 min 05 s"),
        (3599.4, "59 min 59 s"),
        (3725.0, "1 h 02 min"),
        (-1.0, "0.0 s"),
    ],
)
def test_format_seconds(seconds: float, text: str) -> None:
    assert format_seconds(seconds) == text


def test_real_clock_smoke() -> None:
    out = io.StringIO()
    with Progress(2, "real", stream=out, force=True) as p:
        p.step()
        p.step()
    assert lines(out)[-1].startswith("[real] 2/2 (")


def test_clock_starts_when_entering_the_block() -> None:
    clock, out = FakeClock(), io.StringIO()
    p = Progress(1, "x", stream=out, force=True, clock=clock)
    clock.now += 50.0  # setup time before the work starts is not counted
    with p:
        clock.now += 1.0
        p.step()
    assert lines(out) == ["[x] 1/1 (1.0 s elapsed)"]
