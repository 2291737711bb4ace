"""Typer options generated from config dataclasses (xrl_core.cli_options)."""

from dataclasses import dataclass, field, fields

import pytest
import typer
from typer.testing import CliRunner

from xrl_core.agents.config import DQNConfig, SarsaConfig
from xrl_core.cli import app
from xrl_core.cli_options import config_options, field_docs
from xrl_core.experiments.config import SortingSettings


@dataclass(frozen=True)
class Inner:
    rate: float = field(default=0.5, metadata={"min": 0.0, "max": 1.0})
    """How often it happens."""
    flag: bool = True
    """Whether to do it."""


@dataclass(frozen=True)
class Outer:
    size: int = field(default=3, metadata={"min": 1})
    """How many there are;
    over two lines."""
    name: str = "x"
    """What it is called."""
    inner: Inner = field(default_factory=Inner)


def command_app(**kwargs):
    seen = {}
    cli = typer.Typer()

    @cli.command()
    @config_options("config", Outer, **kwargs)
    def run(config: Outer, out: str = typer.Option("o", help="Where.")) -> None:
        seen["config"], seen["out"] = config, out

    return cli, seen


def test_every_field_becomes_an_option_with_its_docstring_as_help():
    cli, seen = command_app(aliases={"inner.rate": "--r"})
    r = CliRunner().invoke(cli, ["--size", "5", "--r", "0.25", "--no-flag", "--out", "p"])
    assert r.exit_code == 0, r.output
    assert seen == {"config": Outer(5, "x", Inner(0.25, False)), "out": "p"}
    CliRunner().invoke(cli, [])
    assert seen["config"] == Outer()
    help_text = " ".join(CliRunner().invoke(cli, ["--help"]).output.split())
    assert "How many there are; over two lines." in help_text
    assert "What it is called." in help_text and "--rate" in help_text
    assert CliRunner().invoke(cli, ["--size", "0"]).exit_code == 2  # below the field's min


def test_excluded_fields_keep_their_defaults_and_clashes_are_refused():
    cli, seen = command_app(exclude={"inner.rate", "name"}, limits={"size": {"max": 4}})
    assert CliRunner().invoke(cli, ["--rate", "0.1"]).exit_code == 2
    assert CliRunner().invoke(cli, ["--size", "5"]).exit_code == 2
    assert CliRunner().invoke(cli, ["--size", "4"]).exit_code == 0
    assert seen["config"] == Outer(size=4)
    with pytest.raises(TypeError, match="size"):
        @config_options("config", Outer)
        def clash(config: Outer, out: str = "", size: int = 0) -> None: ...


@pytest.mark.parametrize("cls", [DQNConfig, SarsaConfig, SortingSettings])
def test_every_hyperparameter_has_a_one_line_docstring(cls):
    docs = field_docs(cls)
    assert set(docs) == {f.name for f in fields(cls)}
    assert all(d and len(d) < 100 for d in docs.values())


def test_the_documented_sorting_flags_still_parse():
    for command in (["train", "sorting"], ["reproduce", "sorting"]):
        text = CliRunner().invoke(app, [*command, "--help"], terminal_width=200).output
        for flag in ("--warmup", "--memory", "--head", "--epsilon-min", "--target-sync",
                     "--train-every", "--max-steps", "--lr", "--batch-size"):
            assert flag in text, (command, flag)
    text = CliRunner().invoke(app, ["reproduce", "sorting", "--help"],
                              terminal_width=200).output
    assert "--r-t" in text and "--checkpoint-every" in text and "--rollouts" in text
