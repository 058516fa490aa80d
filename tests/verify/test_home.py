"""What a run writes outside its output folder: nothing but the FEniCSx JIT cache, also when
HOME cannot hold it (``verify.cli.guards.usable_home``, ``meshes.gmsh_model._fltk_home``), and
never FLTK's system preferences (``meshes.gmsh_model._fltk_preferences_unread``)."""

from __future__ import annotations

import tempfile
from pathlib import Path

from test_fuzz_cli import _env, _layerjam

JIT_CACHE = Path(tempfile.gettempdir()) / "layerjam-test-jit-cache"
FLTK_SYSTEM = Path("/etc/fltk")  # FLTK's system preferences (rewritten by gmsh as root)


def tree(folder: Path) -> dict[str, tuple[int, int]]:
    """Every file and folder below ``folder``: path -> (mtime [ns], size)."""
    if not folder.is_dir():
        return {}
    return {str(p): (p.stat().st_mtime_ns, p.stat().st_size) for p in folder.rglob("*")}


def test_home_unusable_gets_a_private_cache(tmp_path):
    """HOME=/dev/null: the JIT cache, the config look-ups and matplotlib's folder go elsewhere;
    the mesh (which JIT-compiles an element) and the plot are made, stderr stays empty."""
    env = _env(HOME="/dev/null")
    for key in ("XDG_CACHE_HOME", "XDG_CONFIG_HOME", "MPLCONFIGDIR"):
        env.pop(key, None)
    mesh = _layerjam("mesh", "--n-layers", "2", "--out", str(tmp_path / "m"), env=env)
    assert mesh.returncode == 0 and mesh.stderr == "", mesh.stderr
    plot = _layerjam("analytic", "--out", str(tmp_path / "a"), env=env)
    assert plot.returncode == 0 and plot.stderr == "", plot.stderr
    assert (tmp_path / "a" / "curve.png").is_file()


def test_mesh_and_solve_write_only_their_output_and_the_jit_cache(tmp_path):
    """gmsh (through FLTK) rewrote ~/.fltk/fltk.org/fltk.prefs on every run: with a HOME and
    an XDG_CACHE_HOME of their own, a mesh and a tiny solve leave HOME empty."""
    home = tmp_path / "home"
    home.mkdir()
    cache = JIT_CACHE  # its own, kept between runs: a cold JIT cache costs 20 s
    env = _env(HOME=str(home), XDG_CACHE_HOME=str(cache))
    env.pop("XDG_CONFIG_HOME", None)
    env.pop("MPLCONFIGDIR", None)
    mesh = _layerjam("mesh", "--n-layers", "2", "--out", str(tmp_path / "m"), env=env)
    assert mesh.returncode == 0, mesh.stderr
    small = ["--n-layers", "2", "--span", "20", "--overhang", "5", "--element-length", "2"]
    solve = _layerjam("solve", *small, "--w-max", "0.5", "--out", str(tmp_path / "s"), env=env)
    assert solve.returncode == 0, solve.stderr
    assert list(home.rglob("*")) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["home", "m", "s"]


def test_a_plot_writes_nothing_under_home_and_leaves_no_temporary(tmp_path):
    """matplotlib made ~/.config/matplotlib (empty) and ~/.cache/matplotlib/fontlist-*.json on
    every plotting run when MPLCONFIGDIR and XDG_CONFIG_HOME were unset: with a HOME and a
    temporary folder of their own, an analytic plot and a mesh picture leave HOME empty, and
    the run's private matplotlib folder is gone when it ends."""
    home, tmp = tmp_path / "home", tmp_path / "tmp"
    home.mkdir()
    tmp.mkdir()
    env = _env(HOME=str(home), TMPDIR=str(tmp))
    for key in ("XDG_CACHE_HOME", "XDG_CONFIG_HOME", "MPLCONFIGDIR"):
        env.pop(key, None)
    plot = _layerjam("analytic", "--out", str(tmp_path / "a"), env=env)
    assert plot.returncode == 0 and plot.stderr == "", plot.stderr
    assert (tmp_path / "a" / "curve.png").is_file()
    assert list(home.rglob("*")) == [] and list(tmp.iterdir()) == []
    env["XDG_CACHE_HOME"] = str(JIT_CACHE)  # the mesh JIT-compiles an element: a warm cache
    before = tree(JIT_CACHE / "matplotlib")
    png = tmp_path / "mesh.png"
    mesh = _layerjam("mesh", "--n-layers", "2", "--png", str(png), env=env)
    assert mesh.returncode == 0, mesh.stderr
    assert png.is_file() and list(home.rglob("*")) == []
    assert tree(JIT_CACHE / "matplotlib") == before
    assert [p.name for p in tmp.iterdir() if p.name.startswith("layerjam-matplotlib")] == []


def test_the_users_matplotlib_folder_is_kept(tmp_path):
    """MPLCONFIGDIR given: matplotlib uses it (its font list written there), no other."""
    mine = tmp_path / "mine"
    mine.mkdir()
    env = _env(HOME=str(tmp_path / "home"), MPLCONFIGDIR=str(mine), TMPDIR=str(tmp_path))
    plot = _layerjam("analytic", "--out", str(tmp_path / "a"), env=env)
    assert plot.returncode == 0, plot.stderr
    assert list(mine.glob("fontlist-*.json"))
    assert not [p for p in tmp_path.iterdir() if p.name.startswith("layerjam-matplotlib")]


def test_the_private_folder_is_made_once_and_removed(monkeypatch):
    import os

    from layerjam import matplotlib_folder

    monkeypatch.delenv("MPLCONFIGDIR", raising=False)
    monkeypatch.setattr(matplotlib_folder, "_made", [])  # an earlier in-process run's kept
    folder = matplotlib_folder.use_private_folder()
    assert folder is not None and os.environ["MPLCONFIGDIR"] == folder
    assert Path(folder).is_dir() and matplotlib_folder.use_private_folder() is None
    matplotlib_folder.remove_private_folders()
    assert not Path(folder).exists() and "MPLCONFIGDIR" not in os.environ


def test_a_mesh_leaves_fltks_system_preferences_alone(tmp_path):
    """As root, FLTK rewrote /etc/fltk/fltk.org/fltk.prefs when gmsh started. With strace: no
    file under /etc/fltk is opened for writing by the mesh's process (other processes of the
    machine may rewrite it meanwhile); without it: its files' times are unchanged."""
    import shutil
    import subprocess
    import sys

    home = tmp_path / "home"
    home.mkdir()
    env = _env(HOME=str(home), XDG_CACHE_HOME=str(JIT_CACHE))
    argv = [sys.executable, "-m", "verify.cli", "mesh", "--n-layers", "2", "--out"]
    argv += [str(tmp_path / "m")]
    strace = shutil.which("strace")
    system = tree(FLTK_SYSTEM)
    if strace is not None:
        log = tmp_path / "strace.log"
        argv = [strace, "-f", "-e", "trace=open,openat,creat", "-o", str(log), *argv]
    done = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    if strace is not None:
        opened = [x for x in log.read_text().splitlines() if str(FLTK_SYSTEM) in x]
        assert not [x for x in opened if "O_WRONLY" in x or "O_RDWR" in x or "creat" in x]
    else:
        assert tree(FLTK_SYSTEM) == system
