"""``hri import-movingai``: Moving AI MAPF instances as scenarios."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hri_formal.cli.common import (
    Progress,
    QuietOpt,
    check_out_dir,
    finite_float,
    prepare_out_dir,
    reported_errors,
    whole_number,
)

__all__ = ["import_movingai"]


def import_movingai(
    map_file: Annotated[
        Path, typer.Argument(help="Moving AI .map file.", metavar="MAP", show_default=False)
    ],
    scen_file: Annotated[
        Path, typer.Argument(help="Moving AI .scen file.", metavar="SCEN", show_default=False)
    ],
    out: Annotated[
        Path,
        typer.Option(
            "--out", "-o", help="Scenario YAML file to write.", metavar="FILE", show_default=False
        ),
    ],
    agents: Annotated[
        int,
        typer.Option("--agents", "-k", parser=whole_number(1), metavar="K", help="First K agents."),
    ] = 10,
    comm_range: Annotated[
        float | None,
        typer.Option(
            "--comm-range",
            metavar="CELLS",
            help="Every robot's communication range in cells (default: the map's diagonal, "
            "so every robot knows every plan, as in path finding).",
            show_default=False,
            parser=finite_float(2.0),
        ),
    ] = None,
    improve_queries: Annotated[
        int,
        typer.Option(
            "--improve-queries",
            metavar="N",
            parser=whole_number(0),
            help="Model-checker queries the mission may spend improving the team's joint "
            "plan after its planning rounds (protocol.improve_queries; 0: none).",
        ),
    ] = 0,
    quiet: QuietOpt = False,
) -> None:
    """Convert a Moving AI MAPF instance into a scenario (each agent's goal a final goal)."""
    import yaml

    from hri_formal.core.files import write_text_atomic
    from hri_formal.errors import ScenarioError
    from hri_formal.scenario.load import scenario_from_dict
    from hri_formal.scenario.movingai import scenario_data

    progress = Progress(quiet)
    stages = ("reading the map and the agents", "checking the scenario", "writing it")
    with reported_errors(), progress.bar(stages[0], len(stages)) as update:

        def reading(what: str, done: int, total: int) -> None:
            update(done, total=total, description=f"{map_file.name}: {what}")

        # Everything is checked before anything is written: the output path, the inputs,
        # and the scenario they make (its errors name the input files).
        if out.is_dir():
            raise ScenarioError("--out is a folder: give the scenario file to write", str(out))
        check_out_dir(out.parent if str(out.parent) else Path("."))
        data = scenario_data(map_file, scen_file, agents, comm_range, reading)
        if improve_queries:
            data["protocol"] = {**data.get("protocol", {}), "improve_queries": improve_queries}
        update(1, total=len(stages), description=stages[1])
        scenario_from_dict(data, f"{map_file} + {scen_file} (converted)")
        update(2, total=len(stages), description=stages[2])
        prepare_out_dir(out.parent if str(out.parent) else Path("."))
        write_text_atomic(out, yaml.safe_dump(data, sort_keys=False, default_flow_style=None))
        update(3, total=len(stages), description="done")
    progress(f"wrote {out} ({agents} agents)")
