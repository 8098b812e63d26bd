"""Result objects in consoles and notebooks: short reprs, text tables for IPython's pretty
printer, escaped HTML tables for Jupyter."""

import dataclasses
import html.parser

import numpy as np
import pytest

import tethercs as tc
from tethercs.limit_cycles import LimitCycleRun, LimitCycleStudy
from tethercs.nonlinear import NonlinearModel

MARKUP = "<script>alert('x')</script> & <b>bold</b>"


class _Printer:
    """The part of IPython's pretty printer that ``_repr_pretty_`` uses."""

    def __init__(self):
        self.parts = []

    def text(self, value):
        self.parts.append(value)


class _Tags(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.text = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)

    def handle_data(self, data):
        self.text.append(data)


def parse(fragment):
    parser = _Tags()
    parser.feed(fragment)
    parser.close()
    return parser


@pytest.fixture(scope="module")
def marked_case(delaurier):
    """The packaged case under a name full of markup."""
    return dataclasses.replace(delaurier, name=MARKUP)


@pytest.fixture(scope="module")
def results(marked_case):
    """One of each result object, of the case with the marked-up name."""
    eq = marked_case.equilibrium()
    before, after = (tc.roots(marked_case, plane) for plane in ("longitudinal", "lateral"))
    design = tc.DesignResult(
        system=marked_case, variables={"fins.span": 1.5}, initial_abscissa=-0.004,
        final_abscissa=-0.005, certified=True,
        roots_before={(0, "longitudinal"): before, (0, "lateral"): after},
        roots_after={(0, "longitudinal"): before, (0, "lateral"): after},
        active_constraints=[], stats=dict(status="ok", iterations=1, rounds=1, evaluations=2,
                                          time=0.1),
        operating_points=[{}], notes=(MARKUP,))
    sweep = tc.sweep(marked_case, {"environment.wind_speed": [5.0, 6.0]})
    model = tc.linearize(marked_case)
    lumped = NonlinearModel(marked_case, 4).equilibrium()
    G = tc.lumped_ss(marked_case, "longitudinal", elements=6, inputs=["M_y"],
                     outputs=["theta"])
    run = LimitCycleRun(wind_speed=6.0, status="decaying", reason=MARKUP, amplitude=None,
                        period=None, growth_rate=-0.01, frequency=0.02,
                        linear_root=complex(before.dominant), lumped_root=-0.01 + 0.02j,
                        time=np.zeros(2), signal=np.zeros(2))
    return dict(equilibrium=eq, profile=eq.profile, run=run, roots=before, linear=model, plane=model.longitudinal,
                design=design, sweep=sweep, map=sweep["lateral"], lumped=lumped,
                truncation=tc.balanced_truncation(G, 4),
                limit_cycles=LimitCycleStudy(output="y_cm", elements=4, runs=(run,)))


NAMES = ("equilibrium", "profile", "run", "roots", "linear", "plane", "design", "sweep", "map", "lumped",
         "truncation", "limit_cycles")


@pytest.mark.parametrize("name", NAMES)
def test_repr_is_one_short_line(results, name):
    text = repr(results[name])
    assert "\n" not in text and len(text) < 300, text
    assert text.startswith(f"<{type(results[name]).__name__} ") and text.endswith(">")
    assert "array(" not in text and "=" not in text.split(" ", 1)[0]


@pytest.mark.parametrize("name", NAMES)
def test_pretty_printer_shows_the_table(results, name):
    printer = _Printer()
    results[name]._repr_pretty_(printer, cycle=False)
    (shown,) = printer.parts
    assert shown == str(results[name]) and len(shown) < 8000
    assert "\n" in shown or name == "truncation"  # its summary is one line of numbers
    cycled = _Printer()
    results[name]._repr_pretty_(cycled, cycle=True)
    assert cycled.parts == [repr(results[name])]


@pytest.mark.parametrize("name", NAMES)
def test_html_is_a_table_with_the_markup_escaped(results, name):
    fragment = results[name]._repr_html_()
    parsed = parse(fragment)
    assert "table" in parsed.tags and "td" in parsed.tags
    # no tag from the case's text: only the table's own
    assert set(parsed.tags) <= {"div", "strong", "table", "thead", "tbody", "tr", "th", "td",
                                "p"}
    assert "<script" not in fragment and "<b>" not in fragment
    assert len(fragment) < 20000


@pytest.mark.parametrize("name", ("equilibrium", "design", "sweep", "run", "limit_cycles"))
def test_the_case_text_reaches_the_html_as_text(results, name):
    text = "".join(parse(results[name]._repr_html_()).text)
    assert MARKUP in text


def test_equilibrium_and_roots_show_their_tables_not_dataclass_fields(results):
    eq, rs = results["equilibrium"], results["roots"]
    assert "cable tension at the body" in str(eq) and "profile=" not in repr(eq)
    assert "6097" in repr(eq)  # the top tension [N], in the summary
    assert "Re [1/s]" in str(rs) and "function=" not in repr(rs)
    assert f"{rs.dominant:.6g}" in repr(rs) and "certified" in repr(rs)
    cells = parse(rs._repr_html_()).text
    assert f"{rs.roots[0].real:.6g}" in cells
