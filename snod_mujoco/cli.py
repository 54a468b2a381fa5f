"""The `snod` command: argparse front end, no logic of its own.

    snod run [SCENARIO] [--controller NAME] [--seed N] [--duration S]
             [--save FILE.rrd] [--metrics FILE.json] [--no-record]
    snod list
    snod figures [--out DIR]
    snod compare [SCENARIO ...] [--seed N] [--markdown]
    snod campaign CAMPAIGN.toml [--workers N] [--backend local|ray] [--out DIR] ...
    snod campaign export CAMPAIGN.toml INDEX  |  snod campaign summary DIR
    snod map [--grid N] [--t-end S] [--workers N] [--backend local|ray] [--out DIR] ...

Bad input prints one line `error: <file>: <field>: <what is wrong>` and exits with 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import NoReturn

from snod_mujoco.control import controller_names
from snod_mujoco.errors import InputError, SimulationError


class _Parser(argparse.ArgumentParser):
    """argparse with the project's one-line errors (`error: <where>: <what>`, exit 2)."""

    def error(self, message: str) -> NoReturn:
        print(f"error: {self.prog}: arguments: {message} (see --help)", file=sys.stderr)
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="snod", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser("run", help="run a scenario headless")
    run.add_argument(
        "scenario", nargs="?", default=None, help="a name from `snod list` or a .toml path"
    )
    run.add_argument("--controller", choices=controller_names(), default=None)
    run.add_argument("--seed", type=int, default=None)
    run.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    run.add_argument("--save", default=None, metavar="FILE.rrd", help="Rerun recording path")
    run.add_argument("--metrics", default=None, metavar="FILE.json", help="metrics JSON path")
    run.add_argument("--no-record", action="store_true", help="write no Rerun recording")

    sub.add_parser("list", help="list the scenarios that ship")

    fig = sub.add_parser("figures", help="write the paper's analysis figures as PNG files")
    fig.add_argument("--out", default="figures", help="output directory")

    cmp = sub.add_parser("compare", help="S-NOD vs NOD vs goal-only on the shipped scenarios")
    cmp.add_argument("scenarios", nargs="*", help="scenario names or paths (default: all)")
    cmp.add_argument("--seed", type=int, default=None)
    cmp.add_argument("--markdown", action="store_true", help="print a Markdown table")

    from snod_mujoco.campaign.cli import add_parser as add_campaign

    add_campaign(sub)
    from snod_mujoco.maps.cli import add_parser as add_map

    add_map(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "figures":
            from snod_mujoco.figures import write_figures

            for path in write_figures(args.out):
                print(path)
            return 0
        if args.command == "list":
            from snod_mujoco.scenario import list_scenarios

            for name, description in list_scenarios():
                print(f"{name:16s} {description}")
            return 0
        if args.command == "campaign":
            from snod_mujoco.campaign.cli import main as campaign_main

            return campaign_main(args)
        if args.command == "map":
            from snod_mujoco.maps.cli import main as map_main

            return map_main(args)
        if args.command == "compare":
            from snod_mujoco.compare import comparison, format_table

            print(format_table(comparison(args.scenarios, args.seed), markdown=args.markdown))
            return 0
        from snod_mujoco.runner import run_from_cli

        return run_from_cli(args)
    except InputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except SimulationError as err:
        print(f"error: simulation failed: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
