"""The configuration from Python: the CLI's keys, values and messages."""
import json

import pytest

import logpsm


def test_defaults_are_the_cli_configuration(cli):
    # `logpsm config` prints the resolved default configuration: the module's must equal it.
    expected = json.loads(cli("config").stdout)
    got = logpsm.configuration()
    assert {k: v for k, v in got.items() if k != "format"} == \
        {k: v for k, v in expected.items() if k != "format"}
    assert got["format"]["schema"] == "logpsm.config"


def test_values_of_python_types_become_the_cli_text(cli):
    got = logpsm.configuration({"shadow.texels": 2**18, "run.algorithms": ["p", "logp"],
                                "lights.sphere": True}, exp_entries=64)
    expected = json.loads(cli("config", "--set", "shadow.texels=262144", "--set",
                              "run.algorithms=p,logp", "--set", "lights.sphere=true", "--set",
                              "exp.entries=64").stdout)
    for key in ("shadow.texels", "run.algorithms", "lights.sphere", "exp.entries"):
        assert got[key] == expected[key]


def test_the_resolved_form_reads_back_unchanged():
    first = logpsm.configuration({"exp.entries": 32, "shadow.alpha": 0.25})
    assert logpsm.configuration(first) == first


@pytest.mark.parametrize("assignment", ["exp.entriess=3", "exp.entries=abc", "shadow.alpha=2",
                                        "raster.bin_size=48"])
def test_a_bad_key_or_value_raises_the_cli_message(cli, assignment):
    key, value = assignment.split("=")
    result = cli("config", "--set", assignment, check=False)
    assert result.returncode == 2
    with pytest.raises(logpsm.InputError) as error:
        logpsm.configuration({key: value})
    # The CLI prints "logpsm: MESSAGE" and exits 2; the module raises MESSAGE.
    assert result.stderr.strip() == f"logpsm: {error.value}"
    assert isinstance(error.value, ValueError)


def test_config_keys_list_every_key_with_its_default():
    keys = {k["key"]: k for k in logpsm.config_keys()}
    defaults = logpsm.configuration()
    assert set(keys) == set(defaults) - {"format"}
    assert keys["exp.entries"]["default"] == defaults["exp.entries"]
