"""Parameter sets: values from the thesis, sources on every value, strict validation, overrides."""

import json
import re

import pytest

from fwbev_ocp.errors import UserError
from fwbev_ocp.params import available, load
from fwbev_ocp.params.schema import SOURCE_PREFIXES
from helpers import run_cli


def test_shipped_sets_load_with_thesis_values():
    assert available() == ["bev", "hv", "uc"]
    bev, hv = load("bev"), load("hv")
    assert bev["vehicle"]["kerb_mass_kg"] == 1445 and bev["vehicle"]["frontal_area_m2"] == 2.29
    assert bev["vehicle"]["drag_coefficient"] == 0.29 and bev["vehicle"]["wheel_radius_m"] == 0.301
    assert bev["final_drive"]["ratio"] == 7.93 and bev["final_drive"]["efficiency"] == 0.98
    assert (bev["electric_machine"]["max_power_kw"], bev["electric_machine"]["max_torque_nm"]) == (72, 252)
    assert bev["battery"]["n_series"] == 98 and bev["battery"]["discharge_current_limit_a"] == 260
    # Table 8: 1560 kg = kerb + driver + 40 kg flywheel and CVT
    v = hv["vehicle"]
    assert v["kerb_mass_kg"] + v["driver_mass_kg"] + v["extra_mass_kg"] == 1560
    assert hv["electric_machine"]["max_power_kw"] == 45
    assert hv["flywheel"]["inertia_kgm2"] == 0.249 and hv["cvt"]["output_inertia_kgm2"] == 0.067
    assert "flywheel" not in bev


def test_every_value_has_a_source_of_an_accepted_kind():
    for name in available():
        p = load(name)
        for key, _, source in p.rows():
            assert source.startswith(SOURCE_PREFIXES), (name, key, source)
            if source.startswith("assumption"):
                assert len(source) > len("assumption: ") + 10, (name, key, "assumption needs a reason")


def test_hv_inherits_bev_sources():
    hv = load("hv")
    assert hv.source("vehicle.kerb_mass_kg") == "thesis Table 4"
    assert hv.source("hv.electric_machine.max_power_kw").startswith("thesis 4.4")


def write(tmp_path, text, name="set.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def base_text():
    from fwbev_ocp.params.loader import DATA_DIR

    return (DATA_DIR / "bev.yaml").read_text()


@pytest.mark.parametrize("edit, pattern", [
    (("kerb_mass_kg: {value: 1445", "kerb_mass_kgg: {value: 1445"),
     r"set\.yaml:\d+: unknown key vehicle\.kerb_mass_kgg"),
    (("kerb_mass_kg: {value: 1445", "kerb_mass_kg: {value: heavy"),
     r"set\.yaml:\d+: vehicle\.kerb_mass_kg has the wrong type.*allowed: a number in \[300, 5000\]"),
    (("kerb_mass_kg: {value: 1445", "kerb_mass_kg: {value: 1.445"),
     r"set\.yaml:\d+: vehicle\.kerb_mass_kg = 1\.445 is outside the allowed range; allowed: a number in \[300, 5000\]"),
    (("n_series: {value: 98", "n_series: {value: 98.5"), r"battery\.n_series has the wrong type.*integer"),
    (("  ratio: {value: 7.93, source: \"thesis 3.4 (single-speed transmission)\"}\n", ""),
     r"set\.yaml: missing value final_drive\.ratio; allowed: a number in \[1, 30\]"),
    (("source: \"thesis Table 4\"}", "source: \"my guess\"}"), r"vehicle\.kerb_mass_kg needs a source"),
    (("source: \"thesis Table 4\"}", "source: \"thesis  \"}"), r"vehicle\.kerb_mass_kg needs a source"),
    (("source: \"thesis Table 4\"}", "source: \"assumption: \"}"), r"vehicle\.kerb_mass_kg needs a source"),
    (("loss_model: {value: parametric", "loss_model: {value: lookup"),
     r"electric_machine\.loss_model = 'lookup' is not allowed; allowed: one of parametric, map"),
    (("ocv_v: {value: [3.35, ", "ocv_v: {value: ["), r"battery\.ocv_v has 12 values but battery\.soc_points has 13"),
    (("regen:", "regen_x:"), r"unknown section 'regen_x'"),
    (("cell_voltage_max_v: {value: 4.2", "cell_voltage_max_v: {value: 4.0"),
     r"battery\.ocv_v \(3\.35-4\.1\d* V\) must lie within the cell's cut-off voltages"),
    (("ocv_v: {value: [3.35, ", "ocv_v: {value: [3.99, "), r"battery\.ocv_v must not fall as the SOC rises"),
])
def test_strict_validation_names_file_key_and_range(tmp_path, edit, pattern):
    text = base_text()
    assert edit[0] in text
    path = write(tmp_path, text.replace(edit[0], edit[1], 1))
    with pytest.raises(UserError, match=pattern):
        load(path)


def test_set_overrides_and_overlays(tmp_path):
    hv = load("hv", sets=["hv.flywheel.inertia_kgm2=0.3"])
    assert hv["flywheel"]["inertia_kgm2"] == 0.3
    assert hv.source("flywheel.inertia_kgm2") == "override: --set hv.flywheel.inertia_kgm2"
    overlay = write(tmp_path, "flywheel:\n  speed_max_rpm: 32000\nbattery:\n  n_series: 100\n", "over.yaml")
    hv2 = load("hv", overlays=[overlay], sets=["hv.battery.n_series=96"])
    assert hv2["flywheel"]["speed_max_rpm"] == 32000 and hv2["battery"]["n_series"] == 96
    assert hv2.source("flywheel.speed_max_rpm") == "override: over.yaml"
    with pytest.raises(UserError, match=r"--set hv\.flywheel\.inertia_kgm2=-1: flywheel\.inertia_kgm2 = -1 is outside"):
        load("hv", sets=["hv.flywheel.inertia_kgm2=-1"])
    with pytest.raises(UserError, match=r"names parameter set 'bev', but the set in use is 'hv'"):
        load("hv", sets=["bev.vehicle.kerb_mass_kg=1500"])
    with pytest.raises(UserError, match=r"unknown key flywheel\.mass_kg"):
        load("hv", sets=["hv.flywheel.mass_kg=10"])
    bad = write(tmp_path, "flywheel:\n  speed_max_rpm: fast\n", "bad.yaml")
    with pytest.raises(UserError, match=r"bad\.yaml:2: flywheel\.speed_max_rpm has the wrong type"):
        load("hv", overlays=[bad])
    with pytest.raises(UserError, match=r"unknown section 'flywheel'"):
        load("bev", overlays=[overlay])


def test_cross_checks(tmp_path):
    with pytest.raises(UserError, match=r"flywheel\.speed_min_rpm must be below flywheel\.speed_max_rpm"):
        load("hv", sets=["hv.flywheel.speed_min_rpm=31000"])


def test_cli_show_prints_sources_and_exits_2_on_bad_input():
    out = run_cli("fwbev_ocp.params", "show", "hv")
    assert out.returncode == 0, out.stderr
    assert re.search(r"flywheel\.inertia_kgm2\s+0\.249\s+thesis 4\.1", out.stdout)
    assert re.search(r"flywheel_capacity_wh \(eq 8\)\s+255\.99", out.stdout)
    js = run_cli("fwbev_ocp.params", "show", "hv", "--json", "--set", "hv.cvt.pump_power_w=200")
    data = json.loads(js.stdout)
    assert data["values"]["cvt"]["pump_power_w"] == 200
    bad = run_cli("fwbev_ocp.params", "show", "hv", "--set", "hv.flywheel.inertia_kgm2=abc")
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr
    assert "flywheel.inertia_kgm2" in bad.stderr and "[0.001, 10]" in bad.stderr
    unknown = run_cli("fwbev_ocp.params", "show", "nosuchset")
    assert unknown.returncode == 2 and "unknown parameter set" in unknown.stderr


def test_a_key_given_twice_is_an_error_naming_both_lines(tmp_path):
    text = base_text().replace("  driver_mass_kg:",
                               "  kerb_mass_kg: {value: 1500, source: \"thesis x\"}\n  driver_mass_kg:", 1)
    lines = text.splitlines()
    first = next(i for i, ln in enumerate(lines, 1) if ln.startswith("  kerb_mass_kg:"))
    with pytest.raises(UserError, match=rf"set\.yaml:{first + 1}: key 'kerb_mass_kg' given twice \(lines {first} and "
                                        rf"{first + 1}\)"):
        load(write(tmp_path, text))
    over = write(tmp_path, "flywheel:\n  inertia_kgm2: 0.3\nflywheel:\n  speed_max_rpm: 32000\n", "over.yaml")
    with pytest.raises(UserError, match=r"over\.yaml:3: key 'flywheel' given twice \(lines 1 and 3\)"):
        load("hv", overlays=[over])


def test_extends_of_a_missing_set_names_the_file_and_line(tmp_path):
    path = write(tmp_path, "architecture: hv\ndescription: mine\nextends: no_such_parent\n")
    with pytest.raises(UserError, match=r"set\.yaml:3: extends 'no_such_parent': no such parameter set \(looked for "
                                        r".*no_such_parent\.yaml and the shipped sets bev, hv, uc\)"):
        load(path)
    path.write_text("architecture: hv\nextends: [bev]\n")
    with pytest.raises(UserError, match=r"set\.yaml:2: extends must name a parameter set"):
        load(path)
    path.write_text("architecture: hv\nextends: bev\nflywheel:\n  inertia_kgm2: {value: 3e-1, source: \"thesis x\"}\n")
    with pytest.raises(UserError, match="missing value"):        # a real parent: loading goes on to validation
        load(path)


def test_set_values_are_read_as_numbers_and_the_cli_says_so_in_one_line():
    assert load("hv", sets=["hv.flywheel.inertia_kgm2=3e-1"])["flywheel"]["inertia_kgm2"] == 0.3
    ok = run_cli("fwbev_ocp.params", "show", "hv", "--set", "hv.flywheel.inertia_kgm2=3e-1", "--json")
    assert ok.returncode == 0 and json.loads(ok.stdout)["values"]["flywheel"]["inertia_kgm2"] == 0.3


def test_a_directory_is_never_a_parameter_file(tmp_path, monkeypatch):
    # studies.bev --out bev leaves a folder bev/ in the working directory: the shipped set's name still wins
    for name in ("bev", "hv", "somedir"):
        (tmp_path / name).mkdir()
    monkeypatch.chdir(tmp_path)
    assert load("bev").architecture == "bev" and load("hv").architecture == "hv"
    for given in ("somedir", "./bev", str(tmp_path / "hv")):
        with pytest.raises(UserError, match=rf"^{re.escape(given)}: is a directory, not a parameter file; give a "
                                            rf"\.yaml file or a shipped set: bev, hv, uc$"):
            load(given)
    listed = run_cli("fwbev_ocp.params", "list", cwd=tmp_path)
    assert listed.returncode == 0 and "bev" in listed.stdout, listed.stderr
    given = run_cli("fwbev_ocp.params", "show", "./somedir", cwd=tmp_path)
    assert given.returncode == 2 and given.stderr.count("\n") == 1
    assert "somedir: is a directory, not a parameter file" in given.stderr


def test_a_set_extends_its_own_architecture_or_the_bev(tmp_path):
    """A bev set extending the hv set would take the hybrid's EM and drop its flywheel sections without a word."""
    bad = write(tmp_path, "architecture: bev\nextends: hv\n", "mixed.yaml")
    with pytest.raises(UserError, match=r"mixed\.yaml: a bev set cannot extend a hv set \('hv'\)"):
        load(bad)
    good = write(tmp_path, "architecture: hv\nextends: hv\nflywheel:\n  speed_max_rpm: {value: 31000, source: "
                 "\"assumption: a test\"}\n", "child.yaml")
    assert load(good)["flywheel"]["speed_max_rpm"] == 31000


def test_an_overlay_names_no_other_architecture_and_extends_nothing(tmp_path):
    other = write(tmp_path, "architecture: hv\nbattery:\n  n_series: 100\n", "over_hv.yaml")
    with pytest.raises(UserError, match=r"over_hv\.yaml: an overlay for the hv vehicle applied to a bev set"):
        load("bev", overlays=[other])
    assert load("hv", overlays=[other])["battery"]["n_series"] == 100       # its own architecture: fine
    extending = write(tmp_path, "extends: bev\nbattery:\n  n_series: 100\n", "over_ext.yaml")
    with pytest.raises(UserError, match=r"over_ext\.yaml: an overlay changes values .* extends nothing"):
        load("bev", overlays=[extending])
