"""End-to-end checks of `tdsuspension reproduce --quick` and the report writers."""

import json
from html.parser import HTMLParser
from pathlib import Path

import pytest

from cli_helpers import assert_one_line_error, run_cli
from tdsuspension.report.document import Equation, Figure, Section, Table, write_html, write_markdown
from tdsuspension.report.errata import as_markdown

ROOT = Path(__file__).resolve().parents[1]


class _Collector(HTMLParser):
    def __init__(self):
        super().__init__()
        self.sources, self.links, self.tags = [], [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        attrs = dict(attrs)
        if "src" in attrs:
            self.sources.append(attrs["src"])
        if tag == "link" and "href" in attrs:
            self.links.append(attrs["href"])


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep") / "results"
    proc = run_cli("reproduce", "--quick", "--out", str(out), "--seed", "7", timeout=900)
    assert proc.returncode == 0, proc.stderr
    return out, proc


def test_every_file_present(quick_report):
    out, proc = quick_report
    for name in ("report.html", "report.md", "results.json"):
        assert (out / name).is_file()
    assert list((out / "figures").glob("*.png"))
    assert "[1/" in proc.stderr  # progress per stage on stderr


def test_results_json_has_documented_keys(quick_report):
    out, _ = quick_report
    data = json.loads((out / "results.json").read_text())
    assert data["generator"] == "tdsuspension-reproduction"
    for key in ("model", "frequency_response", "stability", "metadata"):
        assert key in data
    assert data["metadata"]["seed"] == 7 and data["metadata"]["quick"] is True
    assert "numpy" in data["metadata"]["versions"]
    peaks = data["frequency_response"]["passive_peaks"]
    assert round(peaks["H1"][0]["magnitude"], 1) == 15.9


def test_html_parses_and_embeds_every_image(quick_report):
    out, _ = quick_report
    parser = _Collector()
    parser.feed((out / "report.html").read_text())
    assert parser.sources, "no images in the report"
    assert all(s.startswith("data:image/png;base64,") for s in parser.sources)
    assert not parser.links
    md = (out / "report.md").read_text()
    for figure in (out / "figures").glob("*.png"):
        assert f"figures/{figure.name}" in md


def test_existing_foreign_directory_is_refused(tmp_path):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    assert_one_line_error(run_cli("reproduce", "--quick", "--out", str(foreign)),
                          "--out", "not a tdsuspension report")
    assert (foreign / "thesis.tex").read_text() == "precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]  # no partial left behind


def test_writers_escape_and_render(tmp_path):
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure()
    fig.add_subplot().plot([0, 1])
    (tmp_path / "f.png").write_bytes(b"")
    fig.savefig(tmp_path / "f.png")
    sections = [Section("A <b> & c").add("text with `code` and <script>", Equation("x = 1"),
                                         Table("T", ["a", "b"], [["1", "<2>"]], note="n"),
                                         Figure("f.png", "cap"))]
    html_text = write_html(tmp_path / "r.html", "T", sections).read_text()
    assert "<script>" not in html_text and "&lt;script&gt;" in html_text
    assert "<code>code</code>" in html_text
    md = write_markdown(tmp_path / "r.md", "T", sections).read_text()
    assert "| 1 | <2> |" in md and "![cap](f.png)" in md


def test_docs_errata_is_generated_from_the_package():
    assert (ROOT / "docs" / "errata.md").read_text() == as_markdown()
