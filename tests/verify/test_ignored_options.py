"""Options that were silently ignored or misread: each is honoured or refused in one line."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_cases_schema import GOOD

from verify.cli import main


def test_mesh_png_writes_exactly_the_file_it_names(tmp_path, capsys, monkeypatch):
    """The picture goes to a temporary ending in .png and is renamed to the name printed (a
    name without .png was refused; pyvista wrote ``X.png`` for ``X``)."""
    import meshes.plot

    def plot(stack, path):
        assert str(path).endswith(".png") and Path(path).parent == tmp_path
        Path(path).write_bytes(b"\x89PNG picture")

    monkeypatch.setattr(meshes.plot, "plot_mesh", plot)
    png = tmp_path / "mesh.png"
    argv = ["mesh", "--n-layers", "2", "--span", "20", "--overhang", "2", "--png", str(png)]
    assert main(argv) == 0
    assert f"wrote {png}\n" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mesh.png"]
    assert png.read_bytes() == b"\x89PNG picture"


def test_store_reference_writes_into_the_reference_dir_given(tmp_path, capsys, monkeypatch):
    import verify.cli.verify as command

    stored = []
    monkeypatch.setattr(command, "run_cases", lambda *args, **kwargs: None)
    monkeypatch.setattr(
        command, "store_reference", lambda case, cache, reference: stored.append(reference)
    )
    cases = tmp_path / "cases"
    cases.mkdir()
    (cases / "x.toml").write_text(GOOD)
    target = tmp_path / "my-reference"
    argv = ["verify", "--cases-dir", str(cases), "--out", str(tmp_path / "o")]
    argv += ["--cache", str(tmp_path / "c"), "--case-index", "0"]
    assert main([*argv, "--store-reference", "--reference-dir", str(target)]) == 0
    assert stored == [target]  # not the checkout's reference/


@pytest.mark.parametrize("option", ["--out", "--reference-dir", "--fe-reference", "--case"])
def test_compare_refuses_an_empty_path(option, tmp_path, capsys, monkeypatch):
    """An empty path is refused in one line naming the option (``Path('')`` is the working
    folder: ``compare --out ''`` wrote its files there)."""
    monkeypatch.chdir(tmp_path)
    assert main(["compare", option, ""]) == 2
    err = capsys.readouterr().err
    assert option in err and "empty path" in err and "Traceback" not in err, err
    assert list(tmp_path.iterdir()) == []  # nothing written in the working folder


@pytest.mark.parametrize(
    "argv",
    [
        ["analytic", "--w-max=--", "--out", "o"],
        ["solve", "--w-max=--", "--out", "o"],
        ["mesh", "--span=--", "--out", "o"],
        ["compare", "--measured", "m.csv", "--preset", "paper-n20", "--seed=--"],
        ["compare", "--measured", "m.csv", "--preset", "paper-n20", "--samples=--"],
    ],
)
def test_an_option_given_as_dash_dash_is_refused_naming_it(argv, tmp_path, capsys, monkeypatch):
    """argparse drops the '--' of ``--seed=--`` and hands the command an empty list: a
    TypeError in the seed's range check before this."""
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    option = next(w for w in argv if w.endswith("=--"))[: -len("=--")]
    assert err.count("\n") == 1 and f"{option}: '--' is not a value" in err, err
    assert not (tmp_path / "o").exists()
