"""The exercise mechanism: comparisons, messages, stripping solutions, student copies."""

import json

import numpy as np
import pytest

from rlbook_lib.exercises import Checker, ExerciseError, compare, make_student_copies, strip_solutions


def test_compare_names_the_first_difference_by_label():
    msg = compare(np.array([10.0, 3.0, 0.0]), np.array([10.0, 3.0, 4.0]), what="V", labels=["D", "B", "C"])
    assert msg == "V(C) expected 4, got 0"
    assert compare(np.ones(3), np.ones(3)) is None
    assert "expected shape (3,), got (2,)" in compare(np.ones(2), np.ones(3))
    assert compare(1.0, 1.0 + 1e-9) is None
    assert compare([-np.inf, 1.0], [-np.inf, 1.0]) is None


def test_checker_reports_iteration_and_hidden_cases():
    c = Checker("value iteration")
    c.expect("worked example, iteration 1", np.array([1.0]), np.array([1.0]))
    c.passed()
    with pytest.raises(ExerciseError, match=r"value iteration, random MDP \(a hidden case\): V\(C\) expected 4, got 0"):
        c.expect("random MDP", np.array([0.0]), np.array([4.0]), hidden=True, what="V", labels=["C"])


def test_checker_turns_not_implemented_into_a_clear_failure():
    def stub():
        raise NotImplementedError

    with pytest.raises(ExerciseError, match="not implemented yet"):
        Checker("x").run(stub)


def test_strip_solutions_keeps_indentation_and_the_rest():
    src = "def f(x):\n    ### BEGIN SOLUTION\n    return 2 * x\n    ### END SOLUTION\n\nprint(f)\n"
    out = strip_solutions(src)
    assert out == 'def f(x):\n    raise NotImplementedError("write your solution here")\n\nprint(f)\n'
    with pytest.raises(ValueError, match="unbalanced"):
        strip_solutions("### BEGIN SOLUTION\nx = 1\n")


def test_student_copies(tmp_path):
    book = tmp_path / "book"
    book.mkdir()
    nb = {"cells": [{"cell_type": "code", "source": ["def f():\n", "    ### BEGIN SOLUTION\n", "    return 1\n", "    ### END SOLUTION\n"],
                     "metadata": {"tags": ["hide-input"]}, "outputs": [{"output_type": "stream", "name": "stdout", "text": "1"}],
                     "execution_count": 3}],
          "metadata": {"widgets": {"state": {}}}, "nbformat": 4, "nbformat_minor": 5}
    (book / "01_x.ipynb").write_text(json.dumps(nb))
    (written,) = make_student_copies(book, tmp_path / "student")
    copy = json.loads(written.read_text())
    cell = copy["cells"][0]
    assert "raise NotImplementedError" in "".join(cell["source"]) and "return 1" not in "".join(cell["source"])
    assert cell["outputs"] == [] and cell["execution_count"] is None and cell["metadata"]["tags"] == []
    assert "widgets" not in copy["metadata"]
