"""``onboard tune`` progress: silent, plain lines, or a tqdm bar counting generations."""

from onboard.commands import tune as command
from onboard.simulate import progress


def test_lines_when_not_on_a_terminal(capsys, monkeypatch):
    monkeypatch.setattr(progress, "on_terminal", lambda: False)
    report = command._reporter(None, progress)
    report("global search start 1/3 (seed 1): generation 4, 10 designs")
    assert capsys.readouterr().err == "onboard tune: global search start 1/3 (seed 1): generation 4, 10 designs\n"


def test_silent_with_no_progress(capsys):
    command._reporter(False, progress)("baseline: objective 2")
    assert capsys.readouterr().err == ""


def test_bar_on_a_terminal_counts_generations(capsys, monkeypatch):
    monkeypatch.setattr(progress, "on_terminal", lambda: True)
    report = command._reporter(None, progress)
    report("baseline: objective 2")
    for k in range(3):
        report(f"global search start 1/1 (seed 1): generation {k}, {k} designs")
    err = capsys.readouterr().err
    assert "onboard tune: baseline: objective 2" in err      # a plain line above the bar
    assert "3 generations" in err.replace("\r", "\n")       # the bar's count
