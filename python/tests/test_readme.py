"""The README's examples run as written (from a scratch folder; the file
example from the repository root)."""

import os
import re

import pytest

from conftest import ROOT

README = ROOT / "python" / "README.md"


def _blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_pddlgym_example(tmp_path, monkeypatch, capsys):
    pytest.importorskip("pddlgym")
    code = _blocks()[0]
    assert len(code.strip().splitlines()) <= 10
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "explodingblocks_rules.rk").exists()
    first = capsys.readouterr().out.splitlines()[0]
    assert first.endswith("local_optimum")


def test_the_file_example(tmp_path, monkeypatch):
    code = _blocks()[1].replace('"tests/fixtures', f'"{ROOT}/tests/fixtures')
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "rules.dat").read_text().startswith("#rules")


def test_the_pddl_planning_example(capsys):
    code = _blocks()[2].replace('"tests/fixtures', f'"{ROOT}/tests/fixtures')
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out.strip()
    assert out == "['movecar(l2)', 'changetire(l2)', 'movecar(l3)'] 1.0", out
