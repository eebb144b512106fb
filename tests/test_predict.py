"""The predict CLI: header matching, separators, malformed input and closed pipes end in one line."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from zubov_exp.paths import REPO_ROOT
from zubov_exp.predict import main

MODEL = REPO_ROOT / "models" / "vdp"
pytestmark = pytest.mark.skipif(not any((MODEL / f).exists() for f in ("model.json", "composite.json")),
                                reason="models/vdp not exported (python -m zubov_exp +experiment=vdp_nn)")
X = np.array([[0.0, 0.1], [2.9, 2.9], [-0.5, 0.5], [1.5, -2.0]])


@pytest.fixture(scope="module")
def model():
    from zubov_exp.models import load_model

    return load_model(MODEL)


def _out(capsys):
    text = capsys.readouterr().out.splitlines()
    assert text[0] == "V_nn,inside_doa,in_region"
    return np.array([[float(v) for v in ln.split(",")] for ln in text[1:]])


def _one_error_line(capsys, *must):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("python -m zubov_exp.predict: error: ")
    for m in must:
        assert m in err[0], err[0]
    return err[0]


def test_header_in_another_order_is_reordered(tmp_path, model, capsys):
    (tmp_path / "perm.csv").write_text("x2,x1\n" + "".join(f"{b},{a}\n" for a, b in X))
    assert main([str(MODEL), str(tmp_path / "perm.csv")]) == 0
    out = _out(capsys)
    np.testing.assert_allclose(out[:, 0], model(X), rtol=1e-7)
    np.testing.assert_array_equal(out[:, 1], model.predict_doa(X).astype(int))
    assert out[0, 1] == 1 and out[1, 1] == 0  # origin inside, far corner outside


def test_header_in_order_and_no_header_agree(tmp_path, capsys):
    np.savetxt(tmp_path / "plain.csv", X, delimiter=",")
    np.savetxt(tmp_path / "named.csv", X, delimiter=",", header="x1, x2", comments="")
    assert main([str(MODEL), str(tmp_path / "plain.csv")]) == 0
    plain = _out(capsys)
    assert main([str(MODEL), str(tmp_path / "named.csv")]) == 0
    np.testing.assert_array_equal(_out(capsys), plain)


@pytest.mark.parametrize("text, must", [
    ("x1,foo\n0,1\n", ["unknown column(s) ['foo']", "missing state(s) ['x2']", "['x1', 'x2']"]),
    ("x1,x1\n0,1\n", ["repeated column(s) ['x1']", "missing state(s) ['x2']"]),
    ("", ["holds no states (empty file)"]),
    ("\n\n", ["holds no states"]),
    ("x1,x2\n", ["header but no rows"]),
    ("0,1\n1,abc\n", ["line 2", "'abc' (x2) is not a number"]),
    ("0,1\n1,nan\n", ["line 2", "x2 is nan", "finite"]),
    ("0,1\ninf,1\n", ["line 2", "x1 is inf"]),
    ("0,1\n1,2,3\n", ["line 2", "3 values, expected 2"]),
    ("0\n", ["line 1", "1 values, expected 2"]),
])
def test_malformed_csv_is_one_line_and_exit_2(tmp_path, capsys, text, must):
    (tmp_path / "in.csv").write_text(text)
    assert main([str(MODEL), str(tmp_path / "in.csv")]) == 2
    _one_error_line(capsys, *must)


def _comma_reference(tmp_path, capsys):
    np.savetxt(tmp_path / "comma.csv", X, delimiter=",", fmt="%.18e")
    assert main([str(MODEL), str(tmp_path / "comma.csv")]) == 0
    return _out(capsys)


@pytest.mark.parametrize("sep", [" ", "   ", "\t", " \t ", ";", " ; "],
                         ids=["space", "spaces", "tab", "tab-and-spaces", "semicolon", "semicolon-padded"])
@pytest.mark.parametrize("header", [None, "x1{sep}x2", "x2{sep}x1", "# x1 x2"])
def test_other_separators_read_as_the_comma_file(tmp_path, capsys, sep, header):
    """Space-, tab- and semicolon-separated files, with or without a header (also
    np.savetxt's "# x1 x2"), give the comma file's output: the same decimal strings parsed,
    so the same values (exact)."""
    ref = _comma_reference(tmp_path, capsys)
    rows = X[:, ::-1] if header == "x2{sep}x1" else X
    text = "".join(sep.join(f"{v:.18e}" for v in r) + "\n" for r in rows)
    if header is not None:
        text = header.format(sep=sep) + "\n" + text
    (tmp_path / "in.csv").write_text(text)
    assert main([str(MODEL), str(tmp_path / "in.csv")]) == 0, capsys.readouterr().err
    np.testing.assert_array_equal(_out(capsys), ref)


@pytest.mark.parametrize("header", [None, "x1 x2"])
def test_np_savetxt_defaults_are_read(tmp_path, capsys, header):
    """The issue's file: ``np.savetxt(path, X)`` (spaces, "%.18e"; with ``header=``, a
    "# x1 x2" line), which was taken for a header of unknown columns."""
    ref = _comma_reference(tmp_path, capsys)
    np.savetxt(tmp_path / "states.csv", X, **({} if header is None else {"header": header}))
    assert main([str(MODEL), str(tmp_path / "states.csv")]) == 0, capsys.readouterr().err
    np.testing.assert_array_equal(_out(capsys), ref)


@pytest.mark.parametrize("text, must", [
    ("0,1\n0.5 0.2\n", ["line 2", "expected comma-separated values (as in line 1), found spaces"]),
    ("0,1\n0.5\t0.2\n", ["line 2", "expected comma-separated values (as in line 1), found tabs"]),
    ("0 1\n0.5,0.2\n", ["line 2", "expected space-separated values (as in line 1), found commas"]),
    ("x1\tx2\n0;1\n", ["line 2", "expected space-separated values (as in line 1), found semicolons"]),
    ("0;1\n1;2\n0.5 0.2\n", ["line 3", "expected semicolon-separated values (as in line 1)"]),
    ("0.1 0.2,0.3\n", ["line 1", "found spaces between the numbers '0.1 0.2'"]),
    ("x1;x2\n0,5;0,2\n", ["line 2", "commas and semicolons in one line (decimal commas?)"]),
    ("0,5;0,2\n", ["line 1", "commas and semicolons in one line"]),
    ("0.1 0.2\n0.1 abc\n", ["line 2", "'abc' (x2) is not a number"]),
    ("x1;x2\n0.1;abc\n", ["line 2", "'abc' (x2) is not a number"]),
    ("0.1 0.2\n1e-3 0x1p3\n", ["line 2", "'0x1p3' (x2) is not a number"]),
    ("0.1 0.2 0.3\n", ["line 1", "3 values, expected 2"]),
    ("0\n0 1\n", ["line 1", "1 values, expected 2"]),
    ("# x1 foo\n0 1\n", ["unknown column(s) ['foo']", "missing state(s) ['x2']"]),
])
def test_mixed_or_unparsable_separators_are_one_line_and_exit_2(tmp_path, capsys, text, must):
    (tmp_path / "in.csv").write_text(text)
    assert main([str(MODEL), str(tmp_path / "in.csv")]) == 2
    _one_error_line(capsys, *must)


@pytest.mark.parametrize("arr, must", [
    (np.zeros((3, 3)), "shape (3, 3)"),
    (np.zeros((0, 2)), "shape (0, 2)"),
    (np.array([[0.0, np.nan]]), "row 0, x2 is nan"),
])
def test_malformed_npy_is_one_line_and_exit_2(tmp_path, capsys, arr, must):
    np.save(tmp_path / "in.npy", arr)
    assert main([str(MODEL), str(tmp_path / "in.npy")]) == 2
    _one_error_line(capsys, must)


def test_missing_file_and_wrong_suffix(tmp_path, capsys):
    assert main([str(MODEL), str(tmp_path / "nope.csv")]) == 2
    _one_error_line(capsys, "nope.csv")
    (tmp_path / "x.txt").write_text("0,1\n")
    assert main([str(MODEL), str(tmp_path / "x.txt")]) == 2
    _one_error_line(capsys, ".npy or .csv")


def test_closed_pipe_is_one_line_no_traceback(tmp_path):
    np.savetxt(tmp_path / "many.csv", np.random.default_rng(0).uniform(-3, 3, (20000, 2)), delimiter=",")
    cmd = f"{sys.executable} -m zubov_exp.predict {MODEL} {tmp_path / 'many.csv'} | head -1"
    p = subprocess.run(["bash", "-c", "set -o pipefail; " + cmd], capture_output=True, text=True,
                       cwd=REPO_ROOT, timeout=120)
    assert p.stdout == "V_nn,inside_doa,in_region\n"
    assert p.returncode == 1
    err = p.stderr.strip().splitlines()
    assert len(err) == 3, err  # the level line, the region line, the pipe line
    assert err[0].startswith("python -m zubov_exp.predict: level ")
    assert err[1] == "python -m zubov_exp.predict: 0 of 20000 rows outside the model's region (in_region = 0)"
    assert err[2] == ("python -m zubov_exp.predict: output closed early (broken pipe): not all of "
                      "the 20000 rows were written")


# ---- the region column, the outside count and the level used (issue 26) ------------------

X_OUT = np.array([[0.0, 0.1], [3.5, 0.0], [-0.5, 0.5], [0.0, -3.0 - 1e-6], [3.0, 3.0]])


def _err_lines(capsys):
    return capsys.readouterr().err.strip().splitlines()


def test_in_region_column_and_the_outside_count(tmp_path, model, capsys):
    np.savetxt(tmp_path / "x.csv", X_OUT, delimiter=",", fmt="%.17g")
    assert main([str(MODEL), str(tmp_path / "x.csv"), "--level", "0.99"]) == 0
    captured = capsys.readouterr()
    text = captured.out.splitlines()
    assert text[0] == "V_nn,inside_doa,in_region"
    out = np.array([[float(v) for v in ln.split(",")] for ln in text[1:]])
    inside = np.array([True, False, True, False, True])  # (3, 3) is a corner: inside
    np.testing.assert_array_equal(out[:, 2], inside.astype(int))
    np.testing.assert_array_equal(model.in_region(X_OUT), inside)
    np.testing.assert_allclose(out[:, 0], model(X_OUT), rtol=1e-7)  # V_NN extrapolated
    np.testing.assert_array_equal(out[:, 1], ((model(X_OUT) < 0.99) & inside).astype(int))
    err = captured.err.strip().splitlines()
    assert err == ["python -m zubov_exp.predict: level 0.99 (given: --level)",
                   "python -m zubov_exp.predict: 2 of 5 rows outside the model's region "
                   "(in_region = 0): called unstable (inside_doa = 0)"]


def test_outside_policies_on_the_command_line(tmp_path, model, capsys):
    np.save(tmp_path / "x.npy", X_OUT)
    assert main([str(MODEL), str(tmp_path / "x.npy"), "--outside", "extrapolate"]) == 0
    out = _out(capsys)
    level, _ = model.verdict_level()
    np.testing.assert_array_equal(out[:, 1], (model(X_OUT) < level).astype(int))
    assert main([str(MODEL), str(tmp_path / "x.npy"), "--outside", "raise"]) == 2
    _one_error_line(capsys, "2 of 5 states lie outside the model's region", "row 1, x1 = 3.5")


def test_the_level_line_says_where_the_level_came_from(tmp_path, model, capsys):
    np.save(tmp_path / "x.npy", X)
    assert main([str(MODEL), str(tmp_path / "x.npy")]) == 0
    err = _err_lines(capsys)
    level, why = model.verdict_level()
    if why == "certified":  # models/vdp carries its formal certificate
        assert err[0] == (f"python -m zubov_exp.predict: level {level:.6g} (certified: formal "
                          f"certificate {model.certificate['path']}; --level overrides)")
    else:
        assert err[0] == ("python -m zubov_exp.predict: level 0.99 (default: no certificate "
                          "attached to the model; --level overrides)")
    assert err[1] == "python -m zubov_exp.predict: 0 of 4 rows outside the model's region (in_region = 0)"
    assert main([str(MODEL), str(tmp_path / "x.npy"), "--level", "1.5"]) == 2
    _one_error_line(capsys, "level must lie in (0, 1], got 1.5")


def test_default_level_is_the_certified_one(tmp_path, capsys):
    """A model folder with a certificate beside it: the CLI's default verdicts use its level."""
    from zubov_exp.models import load_model as load
    from zubov_exp.models.composite import save_composite
    from zubov_exp.models.io import attach_certificate

    folder = save_composite(load(MODEL), tmp_path / "m")
    V = load(folder)(X)
    level = float(np.median(V))  # a level that splits X's verdicts
    attach_certificate(folder, {"kind": "statistical", "level": level})
    np.save(tmp_path / "x.npy", X)
    assert main([str(folder), str(tmp_path / "x.npy")]) == 0
    captured = capsys.readouterr()
    out = np.array([[float(v) for v in ln.split(",")] for ln in captured.out.splitlines()[1:]])
    np.testing.assert_array_equal(out[:, 1], (V < level).astype(int))
    assert "(certified: statistical certificate" in captured.err
