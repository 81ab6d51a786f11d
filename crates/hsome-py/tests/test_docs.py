"""The package's own example runs as written."""

import doctest

import hsome


def test_the_package_docstring_example_runs():
    failed, tried = doctest.testmod(hsome)
    assert tried > 0 and failed == 0


def test_the_environments_docstring_example_runs():
    import hsome.envs

    failed, tried = doctest.testmod(hsome.envs)
    assert tried > 0 and failed == 0
