"""hint2.compile and Artifact against the CLI: the same artifact bytes for
every spec of specs/, the same rendered refusals and warnings, the same
automaton text."""

import json
import os
import pathlib
import warnings

import pytest

import hint2
from conftest import CALVIN_ENV, ROOT, TOY_ENV, run_cli, spec_files

SPECS = spec_files()


@pytest.mark.parametrize("spec,env", SPECS, ids=[str(s.relative_to(ROOT)) for s, _ in SPECS])
def test_artifact_bytes_equal_the_clis(cli, spec, env):
    rel, rel_env = spec.relative_to(ROOT), env.relative_to(ROOT)
    want = run_cli([cli["hint2c"], "compile", rel, "--env", rel_env])
    assert want.returncode == 0, want.stderr
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hint2.SpecWarning)
        # From the root, as the CLI ran: the artifact records no paths, only hashes.
        cwd = os.getcwd()
        os.chdir(ROOT)
        try:
            by_path = hint2.compile(str(rel), env=rel_env)
            by_text = hint2.compile(spec.read_text(), env=env)
            by_pathlike = hint2.compile(spec, env=str(env))
        finally:
            os.chdir(cwd)
    assert by_path.to_json() == want.stdout
    assert by_text.to_json() == want.stdout
    assert by_pathlike.to_json() == want.stdout


def test_save_and_load_round_trip_the_bytes(tmp_path):
    art = hint2.compile(SPECS[0][0], env=SPECS[0][1])
    out = tmp_path / "a.json"
    art.save(out)
    assert out.read_text() == art.to_json()
    back = hint2.Artifact.load(out)
    assert back.to_json() == art.to_json()
    assert hint2.Artifact.from_json(art.to_json()).to_json() == art.to_json()


def test_inspection_equals_the_clis(cli, tmp_path):
    spec = ROOT / "specs" / "toy-squares" / "rich.spec"
    art = hint2.compile(spec, env=TOY_ENV)
    path = tmp_path / "rich.json"
    art.save(path)
    got = json.loads(run_cli([cli["hint2c"], "inspect", path, "--json"]).stdout)
    assert art.labels == got["labels"]
    assert art.atoms == [a["name"] for a in got["atoms"]]
    assert art.states == got["states"]
    assert art.initial == got["initial"]
    assert art.accepting == got["accepting"]
    assert list(art.potentials) == got["potentials"]
    assert art.semantic_class == got["semantic_class"]
    assert art.syntactic_class == got["syntactic_class"]
    assert art.stutter_invariant_env == got["stutter_invariant_env"]
    assert art.formula == got["formula"]
    for part in ["whole", "safety", "liveness"]:
        args = [cli["hint2c"], "inspect", path]
        if part != "whole":
            args += ["--part", part]
        assert art.to_hoa(part) == run_cli(args + ["--hoa"]).stdout
        assert art.to_dot(part) == run_cli(args + ["--dot"]).stdout
    with pytest.raises(ValueError, match="part"):
        art.to_dot("both")


BAD = [
    ("F (at_red & ", "E0004"),
    ("F at_rd", None),
    ("F G at_red", None),
    ("let x = 1;\nF (at_red U)", None),
]


@pytest.mark.parametrize("text,code", BAD)
def test_refusals_carry_the_clis_text_and_position(cli, tmp_path, text, code):
    spec = tmp_path / "bad.spec"
    spec.write_text(text)
    want = run_cli([cli["hint2c"], "compile", spec, "--env", TOY_ENV])
    assert want.returncode == 1
    with pytest.raises(hint2.SpecError) as e:
        hint2.compile(str(spec), env=TOY_ENV)
    assert str(e.value) == want.stderr.rstrip()
    assert isinstance(e.value, ValueError)
    # The position is the one the rendered text points at: `┌─ name:line:col`.
    head = next(line for line in want.stderr.splitlines() if "┌─" in line)
    line, column = head.rsplit(":", 2)[-2:]
    assert (e.value.line, e.value.column) == (int(line), int(column))
    first = want.stderr.split("]", 1)[0]
    assert e.value.code == first.split("[", 1)[1]
    if code:
        assert e.value.code == code
    # Text gives the CLI's `-f` rendering.
    want_f = run_cli([cli["hint2c"], "compile", "-f", text, "--env", TOY_ENV])
    with pytest.raises(hint2.SpecError) as e2:
        hint2.compile(text, env=TOY_ENV)
    assert str(e2.value) == want_f.stderr.rstrip()


def test_warnings_are_python_warnings_with_the_clis_text(cli, tmp_path):
    # An unused definition (W0101), and `X` counting steps: not stutter-invariant
    # relative to the env (W0301, Definition 1).
    spec = tmp_path / "next.spec"
    spec.write_text("let unused = at_green;\nat_red & X at_blue")
    want = run_cli([cli["hint2c"], "compile", spec, "--env", TOY_ENV])
    assert want.returncode == 0 and "warning" in want.stderr
    with pytest.warns(hint2.SpecWarning) as record:
        hint2.compile(str(spec), env=TOY_ENV)
    assert [w.category for w in record] == [hint2.SpecWarning] * 2
    assert "\n\n".join(str(w.message) for w in record) == want.stderr.rstrip()
    strict = run_cli([cli["hint2c"], "compile", spec, "--env", TOY_ENV, "--strict"])
    assert strict.returncode == 1
    with pytest.raises(hint2.SpecError) as e:
        hint2.compile(str(spec), env=TOY_ENV, strict=True)
    assert str(e.value) == strict.stderr.rstrip()


def test_gamma_reaches_the_potentials():
    a = hint2.compile("F (at_red & X F at_blue)", env=TOY_ENV, gamma=0.5)
    assert a.gamma == 0.5
    assert sorted(a.potentials) == [0.25, 0.5, 1.0]


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"gamma": 0.0}, "gamma = 0"),
        ({"gamma": 1.5}, "gamma = 1.5"),
        ({"max_states": 0}, "max_states = 0"),
    ],
)
def test_bad_options_are_value_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        hint2.compile("F at_red", env=TOY_ENV, **kwargs)


def test_bad_env_files_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="env file"):
        hint2.compile("F at_red", env=tmp_path / "missing.json")
    bad = tmp_path / "env.json"
    bad.write_text('{"format": "hint2-env", "version": 1, "labels": "a"}')
    with pytest.raises(ValueError, match=r"env file `.*env.json`: .*labels"):
        hint2.compile("F at_red", env=bad)
    with pytest.raises(TypeError):
        hint2.compile(b"F at_red")
    # A missing `.spec` file is a missing file, not a formula to parse.
    with pytest.raises(FileNotFoundError, match="cannot read spec `.*missing.spec`"):
        hint2.compile(str(tmp_path / "missing.spec"))


def test_the_state_limit_stops_the_translation():
    with pytest.raises(hint2.SpecError, match="E0202|states"):
        hint2.compile(" & ".join(f"F a{i}" for i in range(8)), max_states=5)


def test_calvin_specs_compile_against_their_env():
    art = hint2.compile(ROOT / "specs" / "calvin" / "region.spec", env=CALVIN_ENV)
    assert art.atoms == ["unsafe_region"]
    assert art.env_id == "calvin-ur5e"
    assert pathlib.Path(CALVIN_ENV).is_file()


@pytest.mark.filterwarnings("ignore::hint2.SpecWarning")
def test_letters_choose_the_alphabet(tmp_path):
    labels = [f"b{i}" for i in range(20)]
    env = tmp_path / "exclusive.json"
    env.write_text(json.dumps({"format": "hint2-env", "version": 1, "labels": labels,
                               "feasible": {"exclusive": [labels]}, "dt": 0.1}))
    spec = " & ".join(f"G F {b}" for b in labels)
    # 20 propositions: over 2^AP refused, over the 21 feasible letters compiled.
    art = hint2.compile(spec, env=env)
    assert json.loads(art.to_json())["analysis"]["translated_over"] == "sigma_m"
    assert art.states == hint2.compile(spec, env=env, letters="feasible").states
    assert art.semantic_class == "R"
    with pytest.raises(hint2.SpecError, match="at most 16"):
        hint2.compile(spec, env=env, letters="all")
    with pytest.raises(ValueError, match="letters"):
        hint2.compile("F b0", env=env, letters="some")
    # Few propositions: auto is all, and feasible gives the same automaton size.
    small = "F (b0 & X F b1)"
    a, f = hint2.compile(small, env=env), hint2.compile(small, env=env, letters="feasible")
    assert "translated_over" not in json.loads(a.to_json())["analysis"]
    assert json.loads(f.to_json())["analysis"]["translated_over"] == "sigma_m"
    assert a.states == f.states == 3
