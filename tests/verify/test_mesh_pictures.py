"""The report shows the FE mesh: the smallest case of each configuration (three-point bending,
the cantilever with its clamp) meshed and drawn, inlined in index.html and linked from
summary.md at the top of the Overview, its caption naming the case and its element sizes."""

from __future__ import annotations

import html

import pytest

from verify.cases.case_file import load_suite
from verify.report.mesh_pictures import MeshPicture, representatives, write_mesh_pictures
from verify.report.page import ReportContent, html_page, markdown
from verify.report.revisions import Revisions

STAMP = {"date": "2026-12-24 00:00 UTC", "revision": "a" * 40, "software": "none"}
SAME = Revisions("a" * 40, "a" * 40, {})


def test_the_representatives_are_the_smallest_case_of_each_configuration():
    paper = {g: c.name for g, c in representatives(load_suite("paper")).items()}
    # the fewest cells: the 2-layer half model of span 10 mm, the 2-layer 5 mm cantilever
    assert paper == {"three-point": "three-point-n2-Lc5", "cantilever": "cantilever-n2-tip"}
    quick = load_suite("quick")
    only_bending = [c for c in quick if c.configuration.type == "three-point"]
    assert list(representatives(only_bending)) == ["three-point"]


@pytest.fixture(scope="module")
def pictures(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return out, write_mesh_pictures(out, load_suite("quick"))


def test_each_configuration_gets_a_picture_captioned_with_its_case_and_sizes(pictures):
    out, shown = pictures
    assert [p.file for p in shown] == ["mesh_three-point.png", "mesh_cantilever.png"]
    for p in shown:
        assert (out / p.file).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert p.case in p.caption and "element length 1 mm" in p.caption
        assert f"{p.cells} cells" in p.caption and p.cells > 0
    assert shown[1].case == "quick-n4-cantilever-tip" and "root and tip" in shown[1].caption
    assert "load point and support" in shown[0].caption


def test_the_page_shows_the_pictures_at_the_top_of_the_overview(pictures):
    out, shown = pictures
    content = ReportContent([], "t", stamp=STAMP, revisions=SAME, meshes=shown)
    md = markdown(content, out)
    overview = md[md.index("## Overview") :]
    for p in shown:
        assert f"![mesh of {p.case}]({p.file})" in overview and p.caption in overview
    page = html_page(content, out)
    start = page.index("<h2 id='overview'>")
    for p in shown:
        assert page.index(f'alt="mesh of {p.case}" src="data:image/png;base64,') > start
        assert f"<figcaption>{html.escape(p.caption)}</figcaption>" in page
    assert "href='#overview'" in page


def test_a_picture_not_on_disk_is_not_shown_and_a_stale_one_is_removed(tmp_path):
    ghost = MeshPicture("mesh_three-point.png", "c", "three-point", 2, 1.0, 0.25, 1, 2, False, 9)
    content = ReportContent([], "t", stamp=STAMP, revisions=SAME, meshes=[ghost])
    assert "## Overview" not in markdown(content, tmp_path)
    stale = tmp_path / "mesh_cantilever.png"
    stale.write_bytes(b"old")
    bending = [c for c in load_suite("quick") if c.name == "quick-n4-no-overhang"]
    assert [p.case for p in write_mesh_pictures(tmp_path, bending)] == ["quick-n4-no-overhang"]
    assert not stale.exists()
