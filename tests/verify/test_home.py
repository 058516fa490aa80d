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
