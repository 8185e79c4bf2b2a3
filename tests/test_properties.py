"""Property-based tests of the loaders users feed files to: the cycle reader and importers, cycle manifests and
the import command, parameter files, overlays and ``--set`` values.

The property: any input either loads into a valid object (a :class:`DriveCycle` that passes every rule of
``cycles/README.md``; a :class:`ParamSet` whose every value has its schema's type and range) or fails with a
:class:`UserError` whose message is one line (exit status 2 on the command line, no traceback, nothing
written). Examples are few and derandomised (profile ``fast`` in conftest.py) so that the tests sit in the default
selection; ``HYPOTHESIS_PROFILE=explore`` searches far more.
"""

import math
import os
import re
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from fwbev_ocp.cycles.cycle import MAX_GRADE_PCT, MAX_SPEED_KPH, DriveCycle, read_canonical
from fwbev_ocp.cycles.importers import read
from fwbev_ocp.cycles.registry import read_manifest
from fwbev_ocp.errors import UserError
from fwbev_ocp.params import ParamSet, load
from fwbev_ocp.params.loader import DATA_DIR
from fwbev_ocp.params.schema import sections_for

BEV_TEXT = (DATA_DIR / "bev.yaml").read_text()
HV_SECTIONS = sections_for("hv")


# ------------------------------------------------------------------------------------------- the properties
def assert_valid_cycle(c: DriveCycle) -> None:
    t, v = c.time_s, c.speed_kph
    assert t.ndim == 1 and t.size >= 2 and v.shape == t.shape
    assert np.all(np.isfinite(t)) and np.all(np.isfinite(v)) and np.all(np.diff(t) > 0)
    assert np.all(v >= 0) and np.all(v < MAX_SPEED_KPH)
    if c.grade_pct is not None:
        assert c.grade_pct.shape == t.shape and np.all(np.abs(c.grade_pct) <= MAX_GRADE_PCT)


def assert_valid_params(p: ParamSet) -> None:
    for section, fields in sections_for(p.architecture).items():
        assert set(p[section]) == set(fields), section
        for key, f in fields.items():
            value = p[section][key]
            values = value if f.kind == "floats" else [value]
            if f.kind in ("float", "int", "floats"):
                for x in values:
                    assert isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                    assert (f.lo is None or x >= f.lo) and (f.hi is None or x <= f.hi), (section, key, x)
            if f.kind == "int":
                assert isinstance(value, int)
            if f.kind == "str":
                assert isinstance(value, str) and (not f.choices or value in f.choices)
            if f.kind == "bool":
                assert isinstance(value, bool)
            assert p.sources[section][key], (section, key)


def loads_or_fails_in_one_line(call, check):
    """``call()`` either returns an object that ``check`` accepts or raises a one-line UserError."""
    try:
        obj = call()
    except UserError as exc:
        message = str(exc)
        assert message and "\n" not in message and "\r" not in message, repr(message)
        return None
    check(obj)
    return obj


def in_file(text: str | bytes, name: str):
    """Write ``text`` to a fresh temporary file; returns (directory handle, path)."""
    tmp = tempfile.TemporaryDirectory()
    path = Path(tmp.name) / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8", "surrogatepass"))
    return tmp, path


# ------------------------------------------------------------------------------------------- strategies
numbers = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0.0, 1.0, 299.99, 300.0, 30.0, 30.01, -0.0, 1e308, 5e-324]))
number_text = st.one_of(numbers.map(str), st.sampled_from(["3e-1", "1e3", "nan", "inf", "-1", "0x10", "1_0",
                                                           "", " ", "abc", "1,5", "1e400"]))
cell = st.one_of(number_text, st.text(max_size=6))


def csv_text(header: st.SearchStrategy, sep: str = ",") -> st.SearchStrategy:
    row = st.lists(cell, min_size=1, max_size=4).map(sep.join)
    return st.builds(lambda h, rows, end: "\n".join([h, *rows]) + end, header,
                     st.lists(row, max_size=12), st.sampled_from(["", "\n", "\n\n", "\r\n"]))


def monotone_rows(grade: bool) -> st.SearchStrategy:
    """Mostly well-formed traces: increasing times, speeds near the limits (valid and invalid alike)."""
    step = st.floats(0.001, 5.0)
    speed = st.floats(-1.0, 301.0)
    g = st.floats(-31.0, 31.0)
    sample = st.tuples(step, speed, g) if grade else st.tuples(step, speed)
    return st.lists(sample, min_size=0, max_size=30)


def canonical_from_samples(samples, grade: bool) -> str:
    t, rows = 0.0, ["time_s,speed_kph" + (",grade_pct" if grade else "")]
    for s in samples:
        t += s[0]
        rows.append(",".join(f"{x:.6g}" for x in (t, *s[1:])))
    return "\n".join(rows) + "\n"


# ------------------------------------------------------------------------------------------- cycles
@given(st.one_of(csv_text(st.sampled_from(["time_s,speed_kph", "time_s,speed_kph,grade_pct", "time_s", "t,v",
                                           " time_s , speed_kph ", ""])),
                 st.binary(max_size=64)))
def test_any_canonical_file_loads_valid_or_fails_in_one_line(text):
    tmp, path = in_file(text, "c.csv")
    with tmp:
        loads_or_fails_in_one_line(lambda: read_canonical(path), assert_valid_cycle)


@given(st.booleans().flatmap(lambda g: st.tuples(st.just(g), monotone_rows(g))))
def test_near_valid_traces_load_valid_or_fail_in_one_line(case):
    grade, samples = case
    tmp, path = in_file(canonical_from_samples(samples, grade), "c.csv")
    with tmp:
        loads_or_fails_in_one_line(lambda: read_canonical(path), assert_valid_cycle)


@given(st.sampled_from(["epa", "fastsim"]).flatmap(lambda fmt: st.tuples(st.just(fmt), st.one_of(
    csv_text(st.sampled_from(["TITLE\nTest Time, secs\tTarget Speed, mph", "TITLE", "x\ny"]), sep="\t")
    if fmt == "epa" else csv_text(st.sampled_from(["cycSecs,cycMps", "cycSecs,cycMps,cycGrade", "cycMps", "a,b"])),
    st.binary(max_size=64)))))
def test_any_epa_or_fastsim_file_imports_valid_or_fails_in_one_line(case):
    fmt, text = case
    tmp, path = in_file(text, "in.txt")
    with tmp:
        loads_or_fails_in_one_line(lambda: read(path, fmt, "x"), assert_valid_cycle)


@given(st.one_of(
    st.binary(max_size=200),
    st.tuples(st.integers(0, 6), st.integers(0, 3), st.floats(allow_nan=True, allow_infinity=True),
              st.booleans())))
def test_any_advisor_file_imports_valid_or_fails_in_one_line(case):
    from scipy.io import savemat

    tmp = tempfile.TemporaryDirectory()
    with tmp:
        path = Path(tmp.name) / "CYC_X.mat"
        if isinstance(case, bytes):
            path.write_bytes(case)
        else:
            rows, cols, value, with_grade = case
            cyc = np.column_stack([np.arange(rows, dtype=float), np.full(rows, value)])[:, :cols] if cols else \
                np.zeros((rows, 0))
            data = {"cyc_mph": cyc}
            if with_grade:
                data["cyc_grade"] = np.array([[0.0, 0.01], [1e3, value]])
            savemat(path, data)
        loads_or_fails_in_one_line(lambda: read(path, "advisor", "x"), assert_valid_cycle)


manifest_values = st.recursive(st.one_of(st.none(), st.booleans(), numbers, st.text(max_size=8)),
                               lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                       st.dictionaries(st.text(max_size=6), inner, max_size=3)),
                               max_leaves=8)
manifest_entry = st.fixed_dictionaries({}, optional={
    "file": st.one_of(st.sampled_from(["x.csv", "../x.csv", "/abs.csv", "", "sub/x.csv"]), manifest_values),
    "duration_s": manifest_values, "samples": manifest_values, "sha256": st.one_of(st.just("0" * 64), manifest_values)})


@given(st.one_of(manifest_values,
                 st.fixed_dictionaries({"cycles": st.one_of(manifest_values, st.dictionaries(
                     st.one_of(st.text(max_size=6), st.integers()), st.one_of(manifest_entry, manifest_values),
                     max_size=3))})))
def test_any_manifest_reads_or_fails_in_one_line(doc):
    tmp = tempfile.TemporaryDirectory()
    with tmp:
        (Path(tmp.name) / "MANIFEST.yaml").write_text(yaml.safe_dump(doc))

        def check(data):
            assert isinstance(data, dict) and isinstance(data.get("cycles") or {}, dict)

        loads_or_fails_in_one_line(lambda: read_manifest(Path(tmp.name)), check)


@pytest.fixture
def cli(monkeypatch, capsys):
    """Run ``python -m fwbev_ocp.cycles ARGV`` in this process: (exit status, stderr)."""
    from fwbev_ocp.cli import run
    from fwbev_ocp.cycles.__main__ import main

    def call(*argv):
        monkeypatch.setattr("sys.argv", ["fwbev_ocp.cycles", *argv])
        with pytest.raises(SystemExit) as info:
            run(main)
        return info.value.code, capsys.readouterr().err

    return call


@given(name=st.one_of(st.from_regex(r"\A[A-Za-z0-9][A-Za-z0-9_-]{0,10}\Z"), st.text(max_size=12),
                     st.from_regex(r"\A[a-z]{1,4}\n\Z")),
       body=csv_text(st.sampled_from(["cycSecs,cycMps", "cycSecs,cycMps,cycGrade"])),
       manifest=st.one_of(st.none(), st.sampled_from(["cycles: {}\n", "- a\n", "cycles: [\n", "x: 1\nx: 2\n"])))
def test_the_import_command_exits_0_or_2_in_one_line_and_writes_nothing_on_2(cli, name, body, manifest):
    if name.startswith("-") or "\x00" in name:
        name = "x" + name.replace("\x00", "")            # argparse options / argv cannot carry NUL
    tmp = tempfile.TemporaryDirectory()
    with tmp:
        root = Path(tmp.name)
        src = root / "in.csv"
        src.write_text(body)
        out = root / "out"
        out.mkdir()
        if manifest is not None:
            (out / "MANIFEST.yaml").write_text(manifest)
        before = sorted(os.listdir(out))
        status, err = cli("import", str(src), "--format", "fastsim", f"--name={name}", "--out-dir", str(out))
        assert status in (0, 2), err
        if status == 2:
            assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err, err
            assert sorted(os.listdir(out)) == before and sorted(os.listdir(root)) == ["in.csv", "out"]
        else:
            assert re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}", name), name      # a plain name, inside out/
            assert (out / f"{name}.csv").is_file() and read_manifest(out)["cycles"][name]["file"] == f"{name}.csv"
            assert sorted(os.listdir(root)) == ["in.csv", "out"]


# ------------------------------------------------------------------------------------------- parameters
def edit_lines(text: str, edits) -> str:
    lines = text.splitlines()
    for kind, where, extra in edits:
        if not lines:
            break
        i = where % len(lines)
        if kind == "drop":
            del lines[i]
        elif kind == "repeat":
            lines.insert(i, lines[i])
        elif kind == "cut":
            lines[i] = lines[i][: extra % (len(lines[i]) + 1)]
        else:
            lines[i] = lines[i] + kind
    return "\n".join(lines) + "\n"


edits = st.lists(st.tuples(st.sampled_from(["drop", "repeat", "cut", "}", ":", " #", "0", "e3", "\t"]),
                           st.integers(0, 10**6), st.integers(0, 200)), max_size=3)


@given(edits)
def test_a_damaged_parameter_file_loads_valid_or_fails_in_one_line(e):
    tmp, path = in_file(edit_lines(BEV_TEXT, e), "set.yaml")
    with tmp:
        loads_or_fails_in_one_line(lambda: load(path), assert_valid_params)


param_value = st.one_of(numbers, number_text, st.booleans(), st.none(), st.text(max_size=6),
                        st.lists(numbers, max_size=4),
                        st.fixed_dictionaries({"value": numbers}, optional={"source": st.sampled_from(
                            ["thesis x", "my guess", "assumption: reason given", ""])}))
overlay = st.dictionaries(st.one_of(st.sampled_from(sorted(HV_SECTIONS)), st.text(max_size=5)),
                          st.one_of(st.dictionaries(st.one_of(st.sampled_from(sorted({k for s in HV_SECTIONS.values()
                                                                                       for k in s})),
                                                              st.text(max_size=5)),
                                                    param_value, max_size=3), param_value), max_size=3)


@given(st.one_of(overlay, st.lists(st.integers(), max_size=2), st.text(max_size=8)))
def test_any_overlay_loads_valid_or_fails_in_one_line(doc):
    tmp, path = in_file(yaml.safe_dump(doc), "over.yaml")
    with tmp:
        loads_or_fails_in_one_line(lambda: load("hv", overlays=[path]), assert_valid_params)


keys = st.sampled_from([f"{s}.{k}" for s, fields in HV_SECTIONS.items() for k in fields] + ["x.y", "vehicle", ""])


@given(st.lists(st.tuples(st.sampled_from(["", "hv.", "bev."]), keys, st.sampled_from(["=", ""]),
                          st.one_of(number_text, st.text(max_size=6), st.sampled_from(["[1, 2]", "{a: 1}", "true"]))),
                min_size=1, max_size=3))
def test_any_set_value_loads_valid_or_fails_in_one_line(sets):
    texts = [f"{prefix}{key}{eq}{value}" for prefix, key, eq, value in sets]
    loads_or_fails_in_one_line(lambda: load("hv", sets=texts), assert_valid_params)


@pytest.mark.parametrize("key, text, value", [("flywheel.inertia_kgm2", "3e-1", 0.3),
                                             ("cvt.pump_power_w", "1e3", 1000.0),
                                             ("cvt.pump_power_w", "1.5E+1", 15.0), ("flywheel.inertia_kgm2", ".5", 0.5),
                                             ("battery.n_series", "1e2", 100)])
def test_numbers_are_read_as_written(tmp_path, key, text, value):
    section, name = key.split(".")
    got = load("hv", sets=[f"hv.{key}={text}"])[section][name]
    assert got == value and type(got) is type(value)
    over = tmp_path / "o.yaml"
    over.write_text(f"{section}:\n  {name}: {text}\n")
    assert load("hv", overlays=[over])[section][name] == value
