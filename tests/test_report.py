"""End-to-end checks of `tdsuspension reproduce --quick` and the report writers."""

import json
import os
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import HANG, assert_one_line_error, run_cli
from tdsuspension.paper.report.document import Equation, Figure, Section, Table, write_html, write_markdown
from tdsuspension.paper.report.errata import as_markdown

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
    proc = run_cli("reproduce", "--quick", "--out", str(out), "--seed", "7")
    assert proc.returncode == 0, proc.stderr
    return out, proc


def test_every_file_present(quick_report):
    out, proc = quick_report
    for name in ("report.html", "report.md", "results.json"):
        assert (out / name).is_file()
    assert list((out / "figures").glob("*.png"))
    assert "[1/" in proc.stderr  # progress per stage on stderr


def test_results_json_has_documented_keys(quick_report):
    import importlib

    module = importlib.import_module("tdsuspension.paper.report.reproduce")

    out, _ = quick_report
    data = json.loads((out / "results.json").read_text())
    assert data["generator"] == module.MARKER
    assert set(data) == set(module.RESULT_KEYS)
    for key, subkeys in module.RESULT_KEYS.items():
        assert f"``{key}``" in module.__doc__          # documented in the module docstring
        for sub in subkeys:
            assert sub in data[key], (key, sub)
            assert f"``{sub}``" in module.__doc__, sub
    assert data["metadata"]["seed"] == 7 and data["metadata"]["quick"] is True
    assert "numpy" in data["metadata"]["versions"]
    peaks = data["frequency_response"]["passive_peaks"]
    assert round(peaks["H1"][0]["magnitude"], 1) == 15.9
    for name in ("paper-harmonic", "paper-random"):
        road = data["optimization"]["roads"][name]
        for key in ("time", "spectral", "points", "our_optimum", "paper_optimum", "survey"):
            assert key in road
        assert len(road["time"]["history"]["best"]) == data["optimization"]["settings"]["iterations"]
        runs = data["comparison"][name]["controllers"]
        assert set(runs) == {"passive", "backstepping", "delay-paper", "delay-ours", "skyhook",
                             "skyhook-semiactive", "lqr"}
        for run in runs.values():   # both windows, labelled
            assert set(run["rms"]) == set(run["with_transient"]["rms"])
        assert set(data["comfort"][name]["controllers"]) == set(runs)
        assert data["comparison"][name]["paper_table"]["passive"]
    assert "resonators" in data["optimization"]["roads"]["paper-harmonic"]


def test_sections_in_report_order_and_optima_classified(quick_report):
    out, proc = quick_report
    data = json.loads((out / "results.json").read_text())
    md = (out / "report.md").read_text()
    titles = [line[3:] for line in md.splitlines() if line.startswith("## ")]
    assert [t.split(".")[0] for t in titles] == [str(i) for i in range(1, 8)]
    assert titles[3].startswith("4. Choosing the gain and the delay")
    assert titles[6] == "7. Run metadata"
    # computed in another order: the optimisation before the stability stage that marks its optima
    order = data["metadata"]["compute_order"]
    assert order.index("optimization") < order.index("stability")
    assert "optimisation of (g, tau)" in proc.stderr
    labels = {o["label"]: o for o in data["stability"]["optima"]}
    for road, name in (("harmonic", "paper-harmonic"), ("random", "paper-random")):
        ours = data["optimization"]["roads"][name]["our_optimum"]
        entry = labels[f"{road} (ours)"]
        assert (entry["g"], entry["tau"]) == (ours["g"], ours["tau"])
        assert entry["classification"]
        delay = data["comparison"][name]["controllers"]["delay-ours"]["controller"]["parameters"]
        assert (delay["g"], delay["tau"]) == (ours["g"], ours["tau"])
    assert {p["label"] for p in data["stability"]["gain_delay_chart"]["points"]} >= set(labels)


#: The optima as printed in the paper's Section 4 (g in N/m, tau in s).
PRINTED_OPTIMA = {"paper-harmonic": (18815.1534673518, 0.868044394480619),
                  "paper-random": (-33108.79988701554, 0.992053286298810)}


def test_the_paper_optima_are_the_printed_ones_in_every_stage(quick_report):
    from tdsuspension.paper import PAPER_OPTIMA

    out, _ = quick_report
    data = json.loads((out / "results.json").read_text())
    assert PAPER_OPTIMA == {"harmonic optimum": PRINTED_OPTIMA["paper-harmonic"],
                            "random optimum": PRINTED_OPTIMA["paper-random"]}
    for name, (g, tau) in PRINTED_OPTIMA.items():
        road = data["optimization"]["roads"][name]["paper_optimum"]
        assert (road["g"], road["tau"]) == (g, tau)
        delay = data["comparison"][name]["controllers"]["delay-paper"]["controller"]["parameters"]
        assert (delay["g"], delay["tau"]) == (g, tau)
        groups = data["model"]["nondimensional_at_paper_optima"][name.removeprefix("paper-")]
        assert groups["g1"] == g / 8000.0
    labels = {o["label"]: o for o in data["stability"]["optima"]}
    for road in ("harmonic", "random"):
        assert (labels[f"{road} (paper)"]["g"], labels[f"{road} (paper)"]["tau"]) == \
            PRINTED_OPTIMA[f"paper-{road}"]


def _json_numbers(value, out):
    if isinstance(value, bool):
        return out
    if isinstance(value, (int, float)):
        out.append(float(value))
    elif isinstance(value, dict):
        for v in value.values():
            _json_numbers(v, out)
    elif isinstance(value, list):
        for v in value:
            _json_numbers(v, out)
    return out


_NUMBER = re.compile(r"^[+-]?(\d+)(?:\.(\d*))?(?:e([+-]?\d+))?$")


def test_every_table_number_is_in_results_json(quick_report):
    """Each numeric cell of the report's tables is a number of results.json at the precision
    shown (a percentage may show a stored fraction)."""
    import numpy as np

    out, _ = quick_report
    values = np.array(sorted(_json_numbers(json.loads((out / "results.json").read_text()), [])))
    missing, checked = [], 0
    for line in (out / "report.md").read_text().splitlines():
        if not line.startswith("| ") or set(line) <= set("|- "):
            continue
        for cell in (c.strip() for c in line.strip("|").split("|")):
            percent = cell.endswith("%")
            token = cell.rstrip("%").strip()
            match = _NUMBER.match(token)
            if not match:
                continue
            checked += 1
            shown = float(token)
            tol = 0.5 * 10.0 ** (int(match.group(3) or 0) - len(match.group(2) or "")) * (1 + 1e-6)
            ok = False
            for scale in ((1.0, 100.0) if percent else (1.0,)):
                i = np.searchsorted(values, (shown - tol) / scale)
                ok = ok or (i < values.size and abs(values[i] * scale - shown) <= tol)
            if not ok:
                missing.append((cell, line[:100]))
    assert checked > 300
    assert not missing, missing[:10]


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


def _tiny_stage(key, ran=None):
    from tdsuspension.paper.report.document import Section

    def run(ctx):
        if ran is not None:
            ran.append(key)
        ctx.results[key] = {"seed": ctx.seed}
        return Section(key.capitalize()).add(f"stage {key}")

    return run


def test_compute_order_respects_needs_and_report_order():
    from tdsuspension.errors import ParameterError
    from tdsuspension.paper.report.reproduce import STAGES, Stage, compute_order

    keys = [s.key for s in compute_order(STAGES)]
    assert keys.index("optimization") < keys.index("stability") < keys.index("comparison")
    assert keys.index("comparison") < keys.index("comfort")
    assert keys[:2] == ["model", "frequency_response"]
    a, b = Stage("a", "a", _tiny_stage("a"), after=("b",)), Stage("b", "b", _tiny_stage("b"))
    assert [s.key for s in compute_order([a, b])] == ["b", "a"]
    with pytest.raises(ParameterError, match="cycle"):
        compute_order([Stage("a", "a", _tiny_stage("a"), after=("b",)),
                       Stage("b", "b", _tiny_stage("b"), after=("a",))])
    with pytest.raises(ParameterError, match="no such stage"):
        compute_order([Stage("a", "a", _tiny_stage("a"), after=("zzz",))])


def test_stages_run_in_need_order_and_sections_keep_report_order(tmp_path):
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    ran = []
    stages = [Stage("first", "first", _tiny_stage("first", ran), after=("second",)),
              Stage("second", "second", _tiny_stage("second", ran))]
    reproduce(tmp_path / "r", quick=True, stages=stages)
    assert ran == ["second", "first"]
    titles = [line for line in (tmp_path / "r" / "report.md").read_text().splitlines()
              if line.startswith("## ")]
    assert titles == ["## 1. First", "## 2. Second", "## 3. Run metadata"]


def test_a_failing_stage_leaves_no_half_report_and_keeps_the_earlier_one(tmp_path):
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    target = tmp_path / "results"
    reproduce(target, quick=True, seed=1, stages=[Stage("model", "model", _tiny_stage("model"))])
    before = {p.name: p.read_bytes() for p in target.iterdir() if p.is_file()}

    def boom(ctx):
        (ctx.workdir / "figures").mkdir(exist_ok=True)
        (ctx.workdir / "figures" / "half.png").write_bytes(b"x")
        raise RuntimeError("stage failed")

    for error, raising in ((RuntimeError, boom), (KeyboardInterrupt, _interrupt)):
        with pytest.raises(error):
            reproduce(target, quick=True, seed=2,
                      stages=[Stage("model", "model", _tiny_stage("model")), Stage("boom", "boom", raising)])
        assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]     # no partial directory
        assert {p.name: p.read_bytes() for p in target.iterdir() if p.is_file()} == before
        assert not (target / "figures").exists()


def _interrupt(ctx):
    raise KeyboardInterrupt


def test_rerunning_replaces_an_earlier_report(tmp_path):
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    target = tmp_path / "results"

    def with_figure(ctx):        # a figure the earlier run wrote and the next one does not
        (ctx.workdir / "figures").mkdir()
        (ctx.workdir / "figures" / "stale.png").write_bytes(b"old")
        return _tiny_stage("model")(ctx)

    reproduce(target, quick=True, seed=1, stages=[Stage("model", "model", with_figure)])
    assert (target / "figures" / "stale.png").exists()
    reproduce(target, quick=True, seed=5, stages=[Stage("other", "other", _tiny_stage("other"))])
    data = json.loads((target / "results.json").read_text())
    assert data["metadata"]["seed"] == 5 and "other" in data and "model" not in data
    assert not (target / "figures" / "stale.png").exists()               # replaced, not mixed
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]     # no .old or .partial left


def test_window_crossing_is_linear_interpolation():
    import numpy as np

    from tdsuspension.paper.report.comparisons import _crossing

    t = np.linspace(0.0, 10.0, 11)
    assert _crossing(t, 0.5 + 0.1 * t) == pytest.approx(5.0)       # 0.5 + 0.1 T = 1 at T = 5
    assert _crossing(t, 0.55 + 0.1 * t) == pytest.approx(4.5)
    assert _crossing(t, 2.0 - 0.2 * t) == pytest.approx(5.0)       # from above
    assert _crossing(t, np.full(11, 0.5)) is None


def test_swapped_labels_of_the_papers_peaks_make_peak_over_rms_uniform():
    """The erratum on the Section 5.1 labels: as stored (labels exchanged) the peak / RMS ratio
    is the same within 4 % for the four quantities of passive and of backstepping; as printed
    the two accelerations differ by more than 40 %."""
    from tdsuspension.paper.tables import PAPER_TABLES
    from tdsuspension.paper.report.comparisons import PAPER_PEAKS

    for ctrl in ("passive", "backstepping"):
        peaks, rms = PAPER_PEAKS["paper-harmonic"][ctrl], PAPER_TABLES["paper-harmonic"][ctrl]
        ratios = [peaks[q] / rms[q] for q in rms]
        assert max(ratios) / min(ratios) < 1.04
        printed = [peaks["body_acceleration"] / rms["passenger_acceleration"],
                   peaks["passenger_acceleration"] / rms["body_acceleration"]]
        assert max(printed) / min(printed) > 1.4


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs a directory where nothing can be created")
def test_an_uncreatable_report_directory_is_one_line_exit_2():
    """Fails before any stage runs (mkdtemp beside the target), so this is fast."""
    assert_one_line_error(run_cli("reproduce", "--quick", "--out", "/proc/tdsuspension-audit"),
                          "/proc/tdsuspension-audit", "cannot create")


def test_another_vehicle_is_reported_for_itself(quick_report, tmp_path):
    """`reproduce --set`: every number is computed for the user's vehicle, the report says
    at the top that the paper's numbers are Table 1's, and the metadata records it."""
    base_out, _ = quick_report
    params = tmp_path / "car.toml"
    params.write_text("[vehicle]\nm_s = 320.0\n")
    out = tmp_path / "other"
    proc = run_cli("reproduce", "--quick", "--out", str(out), "--seed", "7", "--params", str(params),
                   "--set", "c2=1200")
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "results.json").read_text())
    base = json.loads((base_out / "results.json").read_text())
    meta = data["metadata"]
    assert meta["parameters"]["c2"] == 1200.0 and meta["parameters"]["m_s"] == 320.0
    assert meta["table1"] is False and base["metadata"]["table1"] is True
    assert "--set c2=1200" in meta["command"] and "--params" in meta["command"]
    md = (out / "report.md").read_text()
    assert "another vehicle than the paper's: m_s = 320 (Table 1: 345), c2 = 1200 (Table 1: 1500)" in md
    assert "another vehicle" not in (base_out / "report.md").read_text()
    # the numbers are this vehicle's: the passive |H1| peak against the exact transfer function
    from tdsuspension.frequency import frequency_response
    from tdsuspension.paper import VehicleModel, VehicleParameters

    (h1,) = frequency_response(VehicleModel(VehicleParameters(m_s=320.0, c2=1200.0))).peaks("H1")
    ours = data["frequency_response"]["passive_peaks"]["H1"][0]
    assert ours["magnitude"] == pytest.approx(h1.magnitude, rel=1e-6)
    assert ours["magnitude"] != pytest.approx(base["frequency_response"]["passive_peaks"]["H1"][0]["magnitude"],
                                              rel=1e-3)
    # the comparison and optimisation stages use it too: their passive RMS on the harmonic
    # road (x_r = 0.05 sin 6.6 t) is this vehicle's exact steady state |T(6.6 i)| 0.05 / sqrt(2)
    from tdsuspension.frequency import transfer_function

    t = transfer_function(VehicleModel(VehicleParameters(m_s=320.0, c2=1200.0)), [6.6],
                          outputs=["passenger_acceleration"])["passenger_acceleration"][0]
    exact = abs(t) * 0.05 / np.sqrt(2.0)
    harmonic = data["comparison"]["paper-harmonic"]
    assert harmonic["controllers"]["passive"]["rms"]["passenger_acceleration"] == pytest.approx(exact, rel=5e-3)
    passive_opt = data["optimization"]["roads"]["paper-harmonic"]["passive_rms"]
    assert passive_opt["spectral"]["passenger_acceleration"] == pytest.approx(exact, rel=1e-9)
    assert data["model"]["parameters"]["c2"] == 1200.0


def _stub(key="model"):
    from tdsuspension.paper.report.reproduce import Stage

    return Stage(key, key, _tiny_stage(key))


def _siblings(directory):
    return sorted(p.name for p in directory.iterdir())


def test_a_directory_created_at_the_target_during_the_run_is_left_alone(tmp_path):
    from tdsuspension.errors import ParameterError
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    target = tmp_path / "results"

    def user_creates_it(ctx):
        target.mkdir()
        (target / "thesis.tex").write_text("precious")
        return _tiny_stage("model")(ctx)

    with pytest.raises(ParameterError, match=r"out_dir = .* is not allowed: it exists and is not a tdsuspension report"):
        reproduce(target, quick=True, stages=[Stage("model", "model", user_creates_it)])
    assert (target / "thesis.tex").read_text() == "precious"
    assert _siblings(target) == ["thesis.tex"]
    assert _siblings(tmp_path) == ["results"]            # no partial report, no lock file


def test_an_earlier_report_changed_during_the_run_is_left_alone(tmp_path):
    from tdsuspension.errors import ParameterError
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    target = tmp_path / "results"
    reproduce(target, quick=True, seed=1, stages=[_stub()])
    before = {p.name: p.read_bytes() for p in target.iterdir()}

    def user_adds_a_file(ctx):
        (target / "notes.txt").write_text("mine")
        return _tiny_stage("model")(ctx)

    for progress in (None, lambda line: None):
        with pytest.raises(ParameterError, match=r"holds files that tdsuspension did not write \(notes.txt\)"):
            reproduce(target, quick=True, seed=2, progress=progress,
                      stages=[Stage("model", "model", user_adds_a_file)])
        assert (target / "notes.txt").read_text() == "mine"
        assert {p.name: p.read_bytes() for p in target.iterdir() if p.name != "notes.txt"} == before
        assert _siblings(tmp_path) == ["results"]
        (target / "notes.txt").unlink()


def test_an_earlier_report_replaced_by_a_user_directory_during_the_run_is_left_alone(tmp_path):
    import shutil

    from tdsuspension.errors import ParameterError
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    target = tmp_path / "results"
    reproduce(target, quick=True, seed=1, stages=[_stub()])

    def user_replaces_it(ctx):
        shutil.rmtree(target)
        target.mkdir()
        (target / "results.json").write_text('{"my": "data"}')
        return _tiny_stage("model")(ctx)

    with pytest.raises(ParameterError, match="results.json is not a report's"):
        reproduce(target, quick=True, seed=2, stages=[Stage("model", "model", user_replaces_it)])
    assert _siblings(target) == ["results.json"]
    assert json.loads((target / "results.json").read_text()) == {"my": "data"}


def _with_figure(ctx):
    (ctx.workdir / "figures").mkdir()
    (ctx.workdir / "figures" / "f1.png").write_bytes(b"png")
    return _tiny_stage("model")(ctx)


@pytest.mark.parametrize("extra, shown", [
    ("notes.txt", "notes.txt"), ("figures/mine.png", "figures/mine.png"),
    ("figures/sub/a.png", "figures/sub/"), ("notes/a.txt", "notes/"), ("link", "link"),
])
def test_files_the_report_did_not_write_are_named_and_kept(tmp_path, extra, shown):
    from tdsuspension.errors import ParameterError
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    target = tmp_path / "results"
    reproduce(target, quick=True, seed=1, stages=[Stage("model", "model", _with_figure)])
    path = target / extra
    path.parent.mkdir(parents=True, exist_ok=True)
    if extra == "link":
        path.symlink_to(tmp_path)          # a link is never the report's, wherever it points
    else:
        path.write_text("mine")
    with pytest.raises(ParameterError, match=f"did not write \\({re.escape(shown)}\\)"):
        reproduce(target, quick=True, seed=2, stages=[_stub()])
    assert path.is_symlink() if extra == "link" else path.read_text() == "mine"
    assert json.loads((target / "results.json").read_text())["metadata"]["seed"] == 1


def test_results_json_lists_the_files_the_report_wrote(tmp_path):
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    result = reproduce(tmp_path / "r", quick=True, stages=[Stage("model", "model", _with_figure)])
    files = json.loads((tmp_path / "r" / "results.json").read_text())["metadata"]["files"]
    assert files == ["figures/f1.png", "report.html", "report.md", "results.json"]
    assert result.to_dict()["files"] == files


def test_an_earlier_report_without_a_file_list_is_replaced_only_if_it_holds_known_names(tmp_path):
    from tdsuspension.errors import ParameterError
    from tdsuspension.paper.report.reproduce import MARKER, reproduce

    target = tmp_path / "results"
    (target / "figures").mkdir(parents=True)
    (target / "results.json").write_text(json.dumps({"generator": MARKER}))
    for name in ("report.html", "report.md", "figures/figure2.png"):
        (target / name).write_text("old")
    (target / "figures" / "notes.txt").write_text("mine")
    with pytest.raises(ParameterError, match=r"did not write \(figures/notes.txt\)"):
        reproduce(target, quick=True, stages=[_stub()])
    assert (target / "figures" / "figure2.png").read_text() == "old"
    (target / "figures" / "notes.txt").unlink()
    reproduce(target, quick=True, seed=3, stages=[_stub()])
    assert json.loads((target / "results.json").read_text())["metadata"]["seed"] == 3
    assert not (target / "figures").exists()
    assert _siblings(tmp_path) == ["results"]


@pytest.mark.parametrize("content", ["[1, 2]", '"tdsuspension-reproduction"', "{", "\xff", "dir", "fifo"])
def test_a_results_json_that_is_not_a_reports_is_one_line(tmp_path, content):
    target = tmp_path / "results"
    target.mkdir()
    marker = target / "results.json"
    if content == "dir":
        marker.mkdir()
    elif content == "fifo":
        os.mkfifo(marker)
    else:
        marker.write_bytes(content.encode("latin-1"))
    proc = run_cli("reproduce", "--quick", "--out", "results", cwd=tmp_path)
    assert_one_line_error(proc, "--out = 'results' is not allowed", "not a tdsuspension report")
    assert _siblings(target) == ["results.json"] and _siblings(tmp_path) == ["results"]


def test_a_second_run_into_the_same_directory_is_refused(tmp_path):
    from tdsuspension.errors import ParameterError
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    target = tmp_path / "results"
    refused = []

    def second_run(ctx):
        with pytest.raises(ParameterError, match="another tdsuspension run is writing it") as info:
            reproduce(target, quick=True, stages=[_stub("other")])
        refused.append(str(info.value))
        return _tiny_stage("model")(ctx)

    reproduce(target, quick=True, stages=[Stage("model", "model", second_run)])
    assert refused and "out_dir = " in refused[0]
    assert "model" in json.loads((target / "results.json").read_text())
    assert _siblings(tmp_path) == ["results"]      # the lock file this run created is gone


@pytest.mark.skipif(os.name != "posix", reason="flock")
def test_a_run_holding_the_lock_refuses_the_cli_run(tmp_path):
    import fcntl

    lock = tmp_path / ".results.lock"
    with open(lock, "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        # the lock is held by another process: this one, the run is the console script
        proc = run_cli("reproduce", "--quick", "--out", "results", cwd=tmp_path, process=True)
    assert_one_line_error(proc, "--out = 'results' is not allowed: another tdsuspension run is writing it")
    assert _siblings(tmp_path) == [".results.lock"]      # not ours: left where it was


def test_parents_created_for_a_failed_run_are_removed(tmp_path):
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    (tmp_path / "kept").mkdir()

    def boom(ctx):
        raise RuntimeError("stage failed")

    for error, raising in ((RuntimeError, boom), (KeyboardInterrupt, _interrupt)):
        with pytest.raises(error):
            reproduce(tmp_path / "kept" / "a" / "b" / "c", quick=True,
                      stages=[Stage("boom", "boom", raising)])
        assert _siblings(tmp_path) == ["kept"] and _siblings(tmp_path / "kept") == []


@pytest.mark.skipif(os.name != "posix", reason="SIGTERM")
def test_sigterm_during_reproduce_removes_the_partial_report_and_created_parents(tmp_path):
    import signal
    import subprocess

    from cli_helpers import command

    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.Popen(command() + ["reproduce", "--quick", "--out", "a/b/results"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        first = proc.stderr.readline()
        assert "tdsuspension reproduce: [1/" in first, first
        assert [p.name for p in (tmp_path / "a" / "b").iterdir()][0].startswith(".results.")
        proc.send_signal(signal.SIGTERM)
        _, rest = proc.communicate(timeout=HANG)
    finally:
        proc.kill()
    assert proc.returncode == 128 + signal.SIGTERM, rest
    assert "Traceback" not in rest and "terminated" in rest
    assert _siblings(tmp_path) == []          # no .results.partial-*, no lock, no a/b


def test_every_spectral_j_of_the_search_names_its_spectrum(quick_report):
    """The optimisation section's spectral J is the road's lines (the cross-check of the
    time-domain search): its tables and its text say so, beside the decomposition's row of
    the continuous spectrum, whose value `evaluate --evaluator spectral` gives by default."""
    out, _ = quick_report
    results = json.loads((out / "results.json").read_text())
    assert results["optimization"]["settings"]["spectral_cross_check_spectrum"] == "lines"
    md = (out / "report.md").read_text()
    for title in ("Random road: optima and the paper's point on the same objectives",
                  "Random road: the spectral search from several seeds"):
        header = md[md.index(title):].splitlines()[2]
        assert "| J, spectral (lines) |" in header, (title, header)
    section = md[md.index("Random road: optima"):md.index("why the time-domain J and the spectral J differ")]
    assert "(spectral)" not in section and "(spectral, lines)" in section
    assert "spectral: exact stationary steady state of the road's lines" in section


def test_the_report_takes_its_vehicle_as_a_plant_of_the_papers_structure(tmp_path):
    import dataclasses

    from tdsuspension.errors import ParameterError
    from tdsuspension.models import load_model
    from tdsuspension.paper import VehicleModel, VehicleParameters
    from tdsuspension.paper.report.document import Section
    from tdsuspension.paper.report.reproduce import Stage, reproduce

    seen = []

    def record(ctx):
        seen.append((ctx.parameters, ctx.plant, ctx.model.plant))
        return Section("Vehicle").add("stage vehicle")

    stages = [Stage("vehicle", "vehicle", record)]
    given = VehicleParameters(m_p=80.0, c2=1200.0)
    renamed = dataclasses.replace(given.to_plant(), name="my-seat-car", description="mine")
    reproduce(tmp_path / "a", quick=True, stages=stages, plant=renamed)
    reproduce(tmp_path / "b", quick=True, stages=stages, plant=VehicleModel(parameters=given))
    reproduce(tmp_path / "c", quick=True, stages=stages, parameters=given)
    for parameters, plant, model_plant in seen:
        assert type(parameters) is VehicleParameters and parameters == given
        assert plant == model_plant == given.to_plant()
    with pytest.raises(ParameterError, match=r"plant = 'half-car' is not allowed: the reproduction is of the "
                                             r"paper's seat-quarter-car structure"):
        reproduce(tmp_path / "d", quick=True, stages=stages, plant=load_model("half-car"))
    with pytest.raises(ParameterError, match="plant and parameters are not allowed together"):
        reproduce(tmp_path / "e", quick=True, stages=stages, plant=renamed, parameters=given)
    with pytest.raises(ParameterError, match="plant = 'seat-quarter-car' is not allowed: must be a Plant"):
        reproduce(tmp_path / "f", quick=True, stages=stages, plant="seat-quarter-car")
    assert not (tmp_path / "d").exists() and not (tmp_path / "e").exists() and not (tmp_path / "f").exists()
    assert len(seen) == 3
