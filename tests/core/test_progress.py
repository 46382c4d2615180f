"""Progress of long stages: plain heartbeat lines off a terminal, nothing for a quick stage,
a tqdm bar when asked for one; the wrapped iteration is unchanged."""
import time

from shadebench.core import progress as P


def test_plain_lines_for_a_slow_stage_and_silence_for_a_quick_one(monkeypatch, capsys):
    monkeypatch.setenv("SHADEBENCH_PROGRESS", "plain")
    monkeypatch.setattr(P, "PLAIN_EVERY", 0.3)
    assert list(P.progress(range(3), desc="quick stage")) == [0, 1, 2]
    assert capsys.readouterr().err == ""
    out = []
    for i in P.progress(range(4), desc="slow stage", unit="claims"):
        time.sleep(0.25)
        out.append(i)
    err = capsys.readouterr().err
    assert out == [0, 1, 2, 3]
    assert "[slow stage]" in err and "/4 claims" in err and "ETA" in err
    assert err.strip().splitlines()[-1].startswith("[slow stage] done: 4 claims in")
    with P.stage("one long step"):
        time.sleep(0.7)
    err = capsys.readouterr().err
    assert "[one long step] running" in err and "done: in" in err


def test_bar_mode_draws_a_tqdm_bar(monkeypatch, capsys):
    monkeypatch.setenv("SHADEBENCH_PROGRESS", "bar")
    with P.progress(total=2, desc="bar stage", unit="scenes") as bar:
        bar.update(note="a")
        P.write("a log line")
        bar.update()
    err = capsys.readouterr().err
    assert "bar stage" in err and "/2 [" in err and "a log line" in err
