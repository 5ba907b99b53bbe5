"""`boxfish.view` against `boxfish simulate --html`: the same page data from
the same run, shown inline by a notebook."""

import json
import re

import pytest

import boxfish


def page_data(page):
    m = re.search(r'<script type="application/json" id="boxfish-data">(.*?)</script>', page, re.S)
    assert m, "the page carries its data"
    return json.loads(m.group(1).replace("<\\/", "</"))


def test_a_view_is_the_clis_page_but_for_the_wall_time(cli, tmp_path):
    html = tmp_path / "run.html"
    assert cli("simulate", "forward", "--duration", "2", "--html", str(html)).returncode == 0
    samples, summary = boxfish.simulate("forward", duration=2)
    page = boxfish.view(samples, summary)
    assert isinstance(page, boxfish.Page) and isinstance(page, str)
    ours, theirs = page_data(page), page_data(html.read_text())
    for d in (ours, theirs):
        assert isinstance(d["summary"].pop("wall_time_s"), float)
    assert ours == theirs
    shown = page._repr_html_()
    assert shown.startswith("<iframe") and "srcdoc=" in shown and "&lt;script" in shown
    page.save(tmp_path / "saved.html")
    assert (tmp_path / "saved.html").read_text() == page


def test_a_view_needs_the_summary_of_its_samples():
    samples, summary = boxfish.simulate("forward", duration=0.5)
    with pytest.raises(boxfish.ScenarioError, match="scenario_toml"):
        boxfish.view(samples, {"t_final": 0.5})
    del samples["X"]
    with pytest.raises(boxfish.ScenarioError, match="no column `X`"):
        boxfish.view(samples, summary)
