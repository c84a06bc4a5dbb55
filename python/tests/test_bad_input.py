"""Corrupt and hostile artifact files: ArtifactError naming the field,
never a crash."""

import json

import pytest

import hint2
from conftest import ROOT, TOY_ENV


@pytest.fixture()
def doc():
    art = hint2.compile(ROOT / "specs" / "toy-squares" / "chain-3.spec", env=TOY_ENV)
    return json.loads(art.to_json())


def edit(doc, path, value):
    d = doc
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    return json.dumps(doc)


@pytest.mark.parametrize(
    "path,value,match",
    [
        (["format"], "hint2-env", r"field `format`: expected \"hint2-guidance\""),
        (["version"], 99, "field `version`"),
        (["automaton", "initial"], 99, "automaton"),
        (["potentials"], [0.5], "potentials"),
        (["labels"], "at_red", "field `labels`"),
        (["automaton", "delta_hi"], [[0]], "delta_hi"),
    ],
)
def test_corrupt_artifacts_name_the_field(tmp_path, doc, path, value, match):
    f = tmp_path / "a.json"
    f.write_text(edit(doc, path, value))
    with pytest.raises(hint2.ArtifactError, match=match) as e:
        hint2.Artifact.load(f)
    assert str(f) in str(e.value)
    assert isinstance(e.value, ValueError)
    with pytest.raises(hint2.ArtifactError, match=match):
        hint2.Artifact.from_json(edit(doc, path, value))


def test_truncated_binary_missing_and_huge_files(tmp_path, doc):
    f = tmp_path / "a.json"
    f.write_text(json.dumps(doc)[:100])
    with pytest.raises(hint2.ArtifactError, match="invalid JSON at line 1"):
        hint2.Artifact.load(f)
    f.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ValueError, match="not UTF-8"):
        hint2.Artifact.load(f)
    with pytest.raises(FileNotFoundError, match="cannot read artifact"):
        hint2.Artifact.load(tmp_path / "missing.json")
    with pytest.raises(OSError, match="cannot read artifact"):
        hint2.Artifact.load(tmp_path)
    big = tmp_path / "big.json"
    with open(big, "wb") as out:
        out.truncate((64 << 20) + 1)
    with pytest.raises(ValueError, match="larger than 64 MiB"):
        hint2.Artifact.load(big)


def test_save_refuses_a_folder_and_replaces_files_whole(tmp_path, doc):
    art = hint2.Artifact.from_json(json.dumps(doc))
    with pytest.raises(OSError, match="cannot write"):
        art.save(tmp_path)
    target = tmp_path / "real.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    art.save(link)
    assert link.is_symlink() and target.read_text() == art.to_json()
